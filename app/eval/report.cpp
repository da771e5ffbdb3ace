#include "app/eval/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "app/eval/paper_table.hpp"
#include "app/io/text.hpp"
#include "app/sim/planner_overrides.hpp"

namespace bc {
namespace eval {
namespace {

std::string pct(double v) { return std::isfinite(v) ? cell("%.1f%%", 100.0 * v) : "-"; }

}  // namespace

std::string table_text(const EvalResult& r) {
  std::ostringstream os;
  const int done = r.trials_completed();
  os << "scene " << r.scene;
  if (!r.scene_file.empty()) os << " (" << r.scene_file << ")";
  os << ": T = " << r.ticks << " ticks of " << cell("%g", r.dt) << " s, catch radius " << cell("%g", r.catch_radius)
     << " m\n";
  os << r.trials << " trials, trial i on seed " << r.seed << " + i, every planner on the same seeds";
  if (r.shard_count > 1)
    os << "; shard " << r.shard_index << "/" << r.shard_count << " (trials i with i % " << r.shard_count
       << " == " << r.shard_index << "): " << done << " trials";
  if (!r.merged_from.empty()) os << "; merged from " << r.merged_from.size() << " shards";
  os << "\n";
  if (!r.settings.empty()) os << settings_note(r.settings) << "\n";
  if (r.redraw)
    os << "noise redrawn from tick " << r.redraw->tick << " on (draw " << r.redraw->draw
       << "): the seeds' episodes up to that tick, other turbulence and observation noise after it\n";
  if (r.interrupted) os << "INTERRUPTED: " << done << " trials completed; the numbers below are theirs\n";
  os << "\n";

  const auto stats = planner_stats(r);
  std::size_t w = 7;
  for (const auto& s : stats) w = std::max(w, s.planner.size());
  char line[400];
  std::snprintf(line, sizeof line, "%-*s %5s  %-16s %6s  %-22s %6s %8s %6s %6s  %-15s %7s\n", static_cast<int>(w),
                "planner", "n", "eps mean +- std", "median", "success [95% Wilson]", "reach", "t_reach", "coll.",
                "NEES", "tick ms med/p99", "ep/s");
  os << line;
  for (const auto& s : stats) {
    const std::string eps = cell("%.3f", s.eps_mean) + " +- " + cell("%.3f", s.eps_std) + " m";
    const std::string succ = cell("%5.1f%%", 100.0 * s.success_rate) + " [" + cell("%.1f", 100.0 * s.success_ci95.first) +
                             ", " + cell("%.1f", 100.0 * s.success_ci95.second) + "]";
    const std::string reach_t = std::isfinite(s.reach_time_median) ? cell("%.2f s", s.reach_time_median) : "-";
    const std::string tick = cell("%.2f", s.tick_ms_median) + " / " + cell("%.2f", s.tick_ms_p99);
    std::snprintf(line, sizeof line, "%-*s %5d  %-16s %6s  %-22s %6s %8s %6s %6s  %-15s %7s\n", static_cast<int>(w),
                  s.planner.c_str(), s.episodes, eps.c_str(), cell("%.3f", s.eps_median).c_str(), succ.c_str(),
                  pct(s.reach_rate).c_str(), reach_t.c_str(), cell("%.2f", s.collisions_mean).c_str(),
                  cell("%.2f", s.nees_mean).c_str(), tick.c_str(), cell("%.1f", s.episodes_per_second).c_str());
    os << line;
  }
  os << "\n";
  os << "eps: final distance d(T) of the end effector to the balloon; success: eps <= " << cell("%g", r.catch_radius)
     << " m; reach: ever within it (t_reach: median first time)\n"
        "coll.: base-obstacle + base-wall contacts per episode; NEES: the EKF's mean NEES against the truth "
        "(4 for a consistent filter)\n"
        "tick ms: median of the episodes' median / 99th percentile of the episodes' p99 planning time; "
        "ep/s: episodes per second of one thread\n";

  const auto mc = mcnemar_pairs(r);
  if (!mc.empty()) {
    os << "\nMcNemar's exact test on success, paired by trial (two-sided):\n";
    std::size_t wp = 0;
    for (const auto& m : mc) wp = std::max(wp, m.a.size() + m.b.size() + 4);
    for (const auto& m : mc) {
      const std::string pair = m.a + " vs " + m.b;
      const std::string p = p_value_text(m.p_value);
      std::snprintf(line, sizeof line, "  %-*s  only %s succeeded: %4d, only %s: %4d, both: %4d, neither: %4d   p = %s\n",
                    static_cast<int>(wp), pair.c_str(), m.a.c_str(), m.a_only, m.b.c_str(), m.b_only, m.both, m.neither,
                    p.c_str());
      os << line;
    }
  }
  const auto cal = planner_calibration(r);
  if (!cal.empty()) {
    os << "\nCalibration of the planners' p_catch against success at T (ECE over " << kCalibrationBins
       << " equal-width bins; the constant forecast is the success rate):\n";
    std::snprintf(line, sizeof line, "  %-*s %-5s %5s %5s  %8s  %8s  %6s  %s\n", static_cast<int>(w), "planner", "at",
                  "tick", "n", "Brier", "constant", "ECE", "mean p_catch");
    os << line;
    for (const auto& c : cal) {
      for (std::size_t k = 0; k < c.at.size(); ++k) {
        const Calibration& a = c.at[k];
        double p_sum = 0.0;
        for (const auto& b : a.bins)
          if (b.n > 0) p_sum += b.p_mean * b.n;
        std::snprintf(line, sizeof line, "  %-*s %-5s %5d %5d  %8s  %8s  %6s  %s\n", static_cast<int>(w),
                      c.planner.c_str(), kCalibrationTickNames[k], c.ticks[k], a.n, cell("%.4f", a.brier).c_str(),
                      cell("%.4f", a.brier_constant).c_str(), cell("%.3f", a.ece).c_str(),
                      a.n > 0 ? cell("%.3f", p_sum / a.n).c_str() : "-");
        os << line;
      }
    }
  }
  const double eps_rate = episodes_per_second(r);
  os << "\n" << r.detail.size() << " episodes in " << cell("%.1f", r.wall_seconds) << " s";
  if (r.merged_from.empty()) os << " on " << r.jobs << (r.jobs == 1 ? " thread" : " threads");
  else os << " (sum over the shards)";
  os << ": " << cell("%.1f", eps_rate) << " episodes/s (wall-clock timings vary from run to run)\n";
  return os.str();
}

}  // namespace eval
}  // namespace bc
