#include "app/eval/compare.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "app/eval/eval_files.hpp"
#include "app/eval/result_json.hpp"
#include "app/eval/stats.hpp"
#include "app/io/text.hpp"
#include "app/sim/planner_overrides.hpp"

namespace bc {
namespace eval {
namespace {

// One planner's trials of a result, by trial index.
std::map<int, const TrialResult*> trials_of(const EvalResult& r, const std::string& planner) {
  std::map<int, const TrialResult*> out;
  for (const TrialResult& t : r.detail) {
    if (t.planner == planner) out[t.trial] = &t;
  }
  return out;
}

PlannerComparison compare_planner(const EvalResult& a, const EvalResult& b, const std::string& planner) {
  PlannerComparison c;
  c.planner = planner;
  const auto ta = trials_of(a, planner), tb = trials_of(b, planner);
  std::vector<double> eps_a, eps_b, diff;
  for (const auto& [trial, x] : ta) {
    const auto it = tb.find(trial);
    if (it == tb.end()) continue;
    const TrialResult* y = it->second;
    ++c.pairs;
    c.a_successes += x->success ? 1 : 0;
    c.b_successes += y->success ? 1 : 0;
    if (x->success && !y->success) ++c.a_only;
    if (y->success && !x->success) ++c.b_only;
    eps_a.push_back(x->eps);
    eps_b.push_back(y->eps);
    diff.push_back(y->eps - x->eps);
  }
  c.p_value = mcnemar_exact_p(c.a_only, c.b_only);
  c.eps_a_mean = mean(eps_a);
  c.eps_b_mean = mean(eps_b);
  c.eps_diff_mean = mean(diff);
  const double half = kZ95 * stddev(diff) / std::sqrt(static_cast<double>(diff.size()));
  c.eps_diff_lo = c.eps_diff_mean - half;
  c.eps_diff_hi = c.eps_diff_mean + half;
  return c;
}

std::string settings_or_defaults(const std::vector<SettingOverride>& s) {
  return s.empty() ? "the default settings" : "--set " + overrides_text(s);
}

std::string rate(int k, int n) { return n > 0 ? fmt("%.1f%%", 100.0 * k / n) : "-"; }

// Right-aligned in `width` columns, after two spaces.
std::string col(const std::string& s, std::size_t width) {
  return "  " + std::string(s.size() < width ? width - s.size() : 0, ' ') + s;
}

}  // namespace

Comparison compare_results(const EvalResult& a, const EvalResult& b, const std::string& a_name,
                           const std::string& b_name) {
  if (a.scene_yaml != b.scene_yaml)
    throw std::invalid_argument(b_name + ": scene differs from " + a_name + "'s ('" + b.scene + "' vs '" + a.scene +
                                "', compared as scene_yaml): the trials do not pair");
  if (a.seed != b.seed)
    throw std::invalid_argument(b_name + ": first seed " + std::to_string(b.seed) + " differs from " + a_name + "'s " +
                                std::to_string(a.seed) + ": the trials do not pair");
  Comparison c;
  c.a_name = a_name;
  c.b_name = b_name;
  c.a_settings = a.settings;
  c.b_settings = b.settings;
  c.scene = a.scene;
  c.seed = a.seed;
  for (const std::string& p : a.planners) {
    if (std::find(b.planners.begin(), b.planners.end(), p) == b.planners.end()) continue;
    c.planners.push_back(compare_planner(a, b, p));
    if (c.planners.back().pairs == 0)
      throw std::invalid_argument(b_name + ": no trial of " + p + " in common with " + a_name);
  }
  if (c.planners.empty())
    throw std::invalid_argument(b_name + ": no planner in common with " + a_name + " (" + join(b.planners, ",") +
                                " vs " + join(a.planners, ",") + ")");
  return c;
}

std::string comparison_text(const Comparison& c) {
  std::ostringstream os;
  os << "A: " << c.a_name << " (" << settings_or_defaults(c.a_settings) << ")\n";
  os << "B: " << c.b_name << " (" << settings_or_defaults(c.b_settings) << ")\n";
  os << "scene " << c.scene << ", trial i on seed " << c.seed << " + i in both: paired\n\n";
  os << "planner  pairs  success A  success B  A only  B only  McNemar p  eps A (m)  eps B (m)  eps B - A (m) [95 %]\n";
  for (const PlannerComparison& p : c.planners) {
    std::string name = p.planner;
    name.resize(std::max<std::size_t>(name.size(), 7), ' ');
    os << name << col(std::to_string(p.pairs), 5) << col(rate(p.a_successes, p.pairs), 9)
       << col(rate(p.b_successes, p.pairs), 9) << col(std::to_string(p.a_only), 6) << col(std::to_string(p.b_only), 6)
       << col(cell("%.2g", p.p_value), 9) << col(cell("%.3f", p.eps_a_mean), 9) << col(cell("%.3f", p.eps_b_mean), 9)
       << "  " << cell("%+.3f", p.eps_diff_mean) << " [" << cell("%+.3f", p.eps_diff_lo) << ", "
       << cell("%+.3f", p.eps_diff_hi) << "]\n";
  }
  return os.str();
}

}  // namespace eval

int eval_compare_command(const std::string& a_path, const std::string& b_path, std::ostream& out, std::ostream& err) {
  const std::string who = "balloon eval compare";
  std::vector<eval::EvalResult> results;
  for (const std::string& path : {a_path, b_path}) {
    std::string text;
    if (!eval::read_text_file(path, text)) {
      err << who << ": " << path << ": cannot read\n";
      return 2;
    }
    try {
      results.push_back(eval::parse_result(text, path));
    } catch (const std::exception& e) {
      err << who << ": " << one_line(e.what()) << "\n";
      return 2;
    }
  }
  try {
    out << eval::comparison_text(eval::compare_results(results[0], results[1], a_path, b_path)) << std::flush;
  } catch (const std::invalid_argument& e) {
    err << who << ": " << one_line(e.what()) << "\n";
    return 2;
  }
  return 0;
}

}  // namespace bc
