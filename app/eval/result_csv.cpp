#include "app/eval/result_csv.hpp"

#include <cmath>
#include <sstream>

#include "app/io/number_text.hpp"

namespace bc {
namespace eval {
namespace {

// A cell: the number as the JSON documents write it (app/io/number_text.hpp); empty when not
// finite.
std::string number(double v) { return std::isfinite(v) ? number_text(v) : ""; }

}  // namespace

std::string csv_text(const EvalResult& r) {
  std::ostringstream os;
  os << "trial,seed,planner,eps,success,caught_at,reach_time_s,collisions,";
  for (const ContactPairName& p : kContactPairs) os << p.name << ',';
  os << "nees_mean,observations_rejected,tick_ms_median,tick_ms_p99,episode_ms\n";
  for (const auto& t : r.detail) {
    os << t.trial << ',' << t.seed << ',' << t.planner << ',' << number(t.eps) << ',' << (t.success ? 1 : 0) << ','
       << (t.caught_at ? std::to_string(*t.caught_at) : "") << ','
       << (t.caught_at ? number(*t.caught_at * r.dt) : "") << ',' << t.contacts.base_collisions() << ',';
    for (const ContactPairName& p : kContactPairs) os << t.contacts[p.pair] << ',';
    os << (t.nees_mean ? number(*t.nees_mean) : "") << ',' << t.observations_rejected << ','
       << number(t.tick_ms_median) << ',' << number(t.tick_ms_p99) << ',' << number(t.episode_ms) << '\n';
  }
  return os.str();
}

}  // namespace eval
}  // namespace bc
