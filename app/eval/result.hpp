#pragma once
// What an evaluation produced (docs/evaluation.md): every episode of a run or of a merge of shards,
// and the aggregates the table, the JSON, the paper table and the plot print from it. Pure data and
// pure functions; the runner (runner.hpp) fills a result, result_json.hpp reads and writes it.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/eval/stats.hpp"
#include "engine/world.hpp"
#include "planning/planners/planner_settings.hpp"

namespace bc {
namespace eval {

// The most trials an evaluation may have (--trials, and a JSON's `trials` and shard count).
constexpr int kMaxTrials = 10'000'000;

// One episode of the evaluation.
struct TrialResult {
  int trial = 0;                     // i, 0-based
  std::uint64_t seed = 0;            // S + i
  std::string planner;
  double eps = 0.0;                  // epsilon = d(T), m
  bool success = false;              // eps <= catch_radius
  std::optional<int> caught_at;      // first tick with d <= catch_radius ("reached")
  ContactCounts contacts;            // contacts that began, per pair type
  std::optional<double> nees_mean;   // the EKF's mean NEES against the truth; empty without a filter
  int observations_rejected = 0;
  // The planner's p_catch at the calibration ticks (calibration_ticks: 0, T/2, T-10); empty for a
  // planner without a predictor. Kept per trial so that merged shards calibrate as the whole run.
  std::array<std::optional<double>, 3> p_catch;
  // Timing: wall clock, not reproducible.
  double tick_ms_median = 0.0;       // median over the episode's ticks of plan() time, ms
  double tick_ms_p99 = 0.0;          // 99th percentile of the same, ms
  double episode_ms = 0.0;           // the whole episode (world and planner), ms
};

// The aggregate of one planner over the trials of a result. NaN where undefined (no episodes, the
// std of one, no reached episode, no filter).
struct PlannerStats {
  std::string planner;
  int episodes = 0;
  int successes = 0;
  double success_rate = 0.0;
  std::pair<double, double> success_ci95{0.0, 1.0};  // Wilson
  double eps_mean = 0.0, eps_std = 0.0, eps_median = 0.0;  // m
  double reach_rate = 0.0;           // share of episodes with caught_at set
  double reach_time_median = 0.0;    // median of caught_at * dt over reached episodes, s
  double collisions_mean = 0.0;      // base collisions (base-obstacle + base-wall) per episode
  double nees_mean = 0.0;            // mean over episodes of the episode's mean NEES
  double nees_median = 0.0;          // median of the same (the mean is sensitive to a diverged episode)
  double rejected_mean = 0.0;        // observations rejected per episode
  // Timing.
  double tick_ms_median = 0.0;       // median over episodes of the episode's median tick time, ms
  double tick_ms_p99 = 0.0;          // 99th percentile over episodes of the episode's p99 tick time, ms
  double episodes_per_second = 0.0;  // 1000 / mean episode_ms: one thread's rate
};

// The ticks at which an evaluation scores p_catch against the outcome: 0, T/2 and T-10 (clamped to
// 0..T-1), and their names in the JSON and the table.
constexpr int kCalibrationTicks = 3;
std::array<int, kCalibrationTicks> calibration_ticks(int ticks);
extern const std::array<const char*, kCalibrationTicks> kCalibrationTickNames;  // "0", "T/2", "T-10"

// The calibration of one planner's p_catch at each calibration tick (against success at T).
struct PlannerCalibration {
  std::string planner;
  std::array<int, kCalibrationTicks> ticks{};
  std::array<Calibration, kCalibrationTicks> at;
};

// McNemar's exact test on success between planners a and b over the trials both ran.
struct McNemarResult {
  std::string a, b;
  int a_only = 0;                    // trials where a succeeded and b failed
  int b_only = 0;                    // trials where b succeeded and a failed
  int both = 0, neither = 0;
  double p_value = 1.0;
};

// What an evaluation (or a merge of shards) produced: the run's identity and every episode.
struct EvalResult {
  std::string scene;                 // the scene's name
  std::string scene_file;            // the path it was loaded from (empty if built in code)
  std::string scene_yaml;            // scene_to_yaml: exactly what ran
  double dt = 0.1;                   // s
  int ticks = 0;                     // T
  double catch_radius = 0.3;         // m
  std::uint64_t seed = 0;            // S
  int trials = 0;                    // N of the whole evaluation (all shards)
  std::vector<std::string> planners; // in the order given
  std::vector<SettingOverride> settings;  // the --set overrides every planner ran with
  int shard_index = 0, shard_count = 1;
  std::optional<NoiseRedraw> redraw;  // every episode's noise redrawn from a tick (--redraw); none: the seeds' own
  bool interrupted = false;
  std::vector<TrialResult> detail;   // sorted by trial, then by the planners' order
  // Timing.
  int jobs = 1;
  double wall_seconds = 0.0;
  std::vector<std::string> merged_from;  // the shard files of a merge

  // Distinct trials present in `detail`.
  int trials_completed() const;
};

// The index of `name` in `planners`, or -1.
int planner_index(const std::vector<std::string>& planners, const std::string& name);

// Aggregates over a list of one planner's trials (dt: s per tick, for the reach time).
PlannerStats aggregate(const std::string& planner, const std::vector<TrialResult>& trials, double dt);
// Every planner of the result, in its order.
std::vector<PlannerStats> planner_stats(const EvalResult& result);
// The calibration of every planner of the result that gave p_catch in at least one trial, in its order.
std::vector<PlannerCalibration> planner_calibration(const EvalResult& result);
// McNemar on each planner vs naive, and ekf-pf vs oracle, for the planners present.
std::vector<McNemarResult> mcnemar_pairs(const EvalResult& result);
McNemarResult mcnemar(const EvalResult& result, const std::string& a, const std::string& b);
// Episodes per wall-clock second of the whole run (all threads; for a merge, all shards' episodes
// over the sum of their wall times).
double episodes_per_second(const EvalResult& result);

}  // namespace eval
}  // namespace bc
