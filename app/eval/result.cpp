#include "app/eval/result.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "app/eval/stats.hpp"

namespace bc {
namespace eval {

int planner_index(const std::vector<std::string>& planners, const std::string& name) {
  const auto it = std::find(planners.begin(), planners.end(), name);
  return it == planners.end() ? -1 : static_cast<int>(it - planners.begin());
}

int EvalResult::trials_completed() const {
  std::set<int> t;
  for (const auto& r : detail) t.insert(r.trial);
  return static_cast<int>(t.size());
}

PlannerStats aggregate(const std::string& planner, const std::vector<TrialResult>& trials, double dt) {
  PlannerStats s;
  s.planner = planner;
  s.episodes = static_cast<int>(trials.size());
  std::vector<double> eps, reach_t, coll, nees, rej, tmed, tp99, ep_ms;
  for (const auto& t : trials) {
    eps.push_back(t.eps);
    if (t.success) ++s.successes;
    if (t.caught_at) reach_t.push_back(*t.caught_at * dt);
    coll.push_back(t.contacts.base_collisions());
    if (t.nees_mean) nees.push_back(*t.nees_mean);
    rej.push_back(t.observations_rejected);
    tmed.push_back(t.tick_ms_median);
    tp99.push_back(t.tick_ms_p99);
    ep_ms.push_back(t.episode_ms);
  }
  const double n = static_cast<double>(s.episodes);
  s.success_rate = s.episodes > 0 ? s.successes / n : kNaN;
  s.success_ci95 = s.episodes > 0 ? wilson_interval(s.successes, s.episodes) : std::pair<double, double>{kNaN, kNaN};
  s.eps_mean = mean(eps);
  s.eps_std = stddev(eps);
  s.eps_median = median(eps);
  s.reach_rate = s.episodes > 0 ? static_cast<double>(reach_t.size()) / n : kNaN;
  s.reach_time_median = median(reach_t);
  s.collisions_mean = mean(coll);
  s.nees_mean = mean(nees);
  s.nees_median = median(nees);
  s.rejected_mean = mean(rej);
  s.tick_ms_median = median(tmed);
  s.tick_ms_p99 = percentile(tp99, 0.99);
  const double m = mean(ep_ms);
  s.episodes_per_second = m > 0 ? 1000.0 / m : kNaN;
  return s;
}

std::vector<PlannerStats> planner_stats(const EvalResult& r) {
  std::vector<PlannerStats> out;
  for (const auto& p : r.planners) {
    std::vector<TrialResult> mine;
    for (const auto& t : r.detail)
      if (t.planner == p) mine.push_back(t);
    out.push_back(aggregate(p, mine, r.dt));
  }
  return out;
}

const std::array<const char*, kCalibrationTicks> kCalibrationTickNames = {"0", "T/2", "T-10"};

std::array<int, kCalibrationTicks> calibration_ticks(int ticks) {
  const int last = std::max(ticks - 1, 0);
  return {0, std::clamp(ticks / 2, 0, last), std::clamp(ticks - 10, 0, last)};
}

std::vector<PlannerCalibration> planner_calibration(const EvalResult& r) {
  std::vector<PlannerCalibration> out;
  for (const auto& p : r.planners) {
    PlannerCalibration c;
    c.planner = p;
    c.ticks = calibration_ticks(r.ticks);
    bool any = false;
    for (int k = 0; k < kCalibrationTicks; ++k) {
      std::vector<std::pair<double, bool>> f;
      for (const auto& t : r.detail)
        if (t.planner == p && t.p_catch[static_cast<std::size_t>(k)]) f.emplace_back(*t.p_catch[static_cast<std::size_t>(k)], t.success);
      any = any || !f.empty();
      c.at[static_cast<std::size_t>(k)] = calibration(f);
    }
    if (any) out.push_back(c);
  }
  return out;
}

McNemarResult mcnemar(const EvalResult& r, const std::string& a, const std::string& b) {
  McNemarResult m;
  m.a = a;
  m.b = b;
  std::map<int, bool> sa, sb;
  for (const auto& t : r.detail) {
    if (t.planner == a) sa[t.trial] = t.success;
    if (t.planner == b) sb[t.trial] = t.success;
  }
  for (const auto& [trial, ok_a] : sa) {
    const auto it = sb.find(trial);
    if (it == sb.end()) continue;
    const bool ok_b = it->second;
    if (ok_a && ok_b) ++m.both;
    else if (ok_a) ++m.a_only;
    else if (ok_b) ++m.b_only;
    else ++m.neither;
  }
  m.p_value = mcnemar_exact_p(m.a_only, m.b_only);
  return m;
}

std::vector<McNemarResult> mcnemar_pairs(const EvalResult& r) {
  std::vector<McNemarResult> out;
  const bool has_naive = planner_index(r.planners, "naive") >= 0;
  if (has_naive)
    for (const auto& p : r.planners)
      if (p != "naive") out.push_back(mcnemar(r, p, "naive"));
  if (planner_index(r.planners, "ekf-pf") >= 0 && planner_index(r.planners, "oracle") >= 0)
    out.push_back(mcnemar(r, "ekf-pf", "oracle"));
  return out;
}

double episodes_per_second(const EvalResult& r) {
  return r.wall_seconds > 0 ? static_cast<double>(r.detail.size()) / r.wall_seconds : kNaN;
}

}  // namespace eval
}  // namespace bc
