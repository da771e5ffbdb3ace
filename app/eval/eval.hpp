#pragma once
// `balloon eval` and `balloon eval merge` (docs/evaluation.md, docs/eval-format.md): many seeded,
// paired trials of several planners, run on a pool of threads, summarised in a table, JSON, CSV and
// a plot. Trial i runs every planner on seed S + i, so the planners meet the same start, observation
// noise and turbulence (the world draws each from its own stream of the seed): a paired design.
//
// Reproducibility: every work item (trial, planner) is an independent episode whose result is
// written at its own index, so every field except the timing ones (tick_ms_*, episode_ms,
// episodes_per_second, wall_seconds) is bit-identical for any `jobs` and any sharding.
#include <atomic>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/scene.hpp"
#include "engine/world.hpp"
#include "planning/planners/planner_settings.hpp"

namespace bc {

struct EvalOptions {
  std::string scene_path;            // scene file; when empty, `scene` is evaluated as given
  Scene scene;                       // used only when scene_path is empty (tests: paper_scene())
  std::vector<std::string> planners = {"naive", "ekf", "ekf-pf", "oracle"};  // names of planner_names()
  int trials = 100;                  // N; trial i = 0..N-1 uses seed + i
  std::uint64_t seed = 1;            // S (S + i wraps modulo 2^64)
  std::vector<SettingOverride> settings;  // --set: the planners' settings that differ from the defaults
  int jobs = 0;                      // worker threads; 0: std::thread::hardware_concurrency()
  int shard_index = 0;               // I of --shard I/N, 0-based: this run does trials i with i % N == I
  int shard_count = 1;               // N of --shard I/N
  std::string json_path;             // empty: no JSON
  std::string csv_path;              // empty: no CSV
  std::string table_path;            // empty: none; .md (Markdown) or .tex (LaTeX): paper_table.hpp
  std::string plot_path;             // empty: no plot; must end in .png
  bool force = false;                // overwrite existing outputs
  bool progress = false;             // a progress bar with an ETA on `err` (the CLI: stderr is a terminal)
  const std::atomic<bool>* stop = nullptr;  // raised by SIGINT: finish the episodes in flight, then stop
  // Test hook: called (serialised, from a worker thread) after each episode with the count done so far.
  std::function<void(int done, int total)> on_episode;
};

struct MergeOptions {
  std::vector<std::string> shard_paths;  // JSON files written by `balloon eval --shard I/N --json F`
  std::string json_path;             // the merged JSON; empty: none
  std::string csv_path;              // empty: none
  std::string table_path;            // empty: none; .md or .tex
  std::string plot_path;             // empty: none; must end in .png
  bool force = false;
};

// Exit codes: 0 done; 1 a runtime failure (an episode threw, a write failed); 2 bad input (scene,
// planner, trial count, shard, an output that exists or cannot be written, mismatched shards);
// 130 interrupted (the completed trials are written, marked "interrupted": true).
// The table goes to `out`; errors (one line each) and the progress bar to `err`.
int eval_command(const EvalOptions& options, std::ostream& out, std::ostream& err);
int eval_merge_command(const MergeOptions& options, std::ostream& out, std::ostream& err);
int eval_merge_command(const std::vector<std::string>& shard_paths, const std::string& json_path, bool force,
                       std::ostream& out, std::ostream& err);

namespace eval {

// Parses `I/N` (0 <= I < N, decimal) for --shard; returns the problem as text, or nothing.
std::optional<std::string> parse_shard(const std::string& text, int& index, int& count);
// Splits a comma-separated planner list (`naive,ekf-pf`); checks each name and rejects repeats.
std::optional<std::string> parse_planner_list(const std::string& text, std::vector<std::string>& planners);

// The trials of shard I/N out of `trials`, ascending: i with i % N == I (round robin, so every shard
// gets the same mix of early and late seeds and the shards' sizes differ by at most one).
std::vector<int> shard_trials(int trials, int index, int count);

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
  bool interrupted = false;
  std::vector<TrialResult> detail;   // sorted by trial, then by the planners' order
  // Timing.
  int jobs = 1;
  double wall_seconds = 0.0;
  std::vector<std::string> merged_from;  // the shard files of a merge

  // Distinct trials present in `detail`.
  int trials_completed() const;
};

// Aggregates over a list of one planner's trials (dt: s per tick, for the reach time).
PlannerStats aggregate(const std::string& planner, const std::vector<TrialResult>& trials, double dt);
// Every planner of the result, in its order.
std::vector<PlannerStats> planner_stats(const EvalResult& result);
// McNemar on each planner vs naive, and ekf-pf vs oracle, for the planners present.
std::vector<McNemarResult> mcnemar_pairs(const EvalResult& result);
McNemarResult mcnemar(const EvalResult& result, const std::string& a, const std::string& b);
// Episodes per wall-clock second of the whole run (all threads; for a merge, all shards' episodes
// over the sum of their wall times).
double episodes_per_second(const EvalResult& result);

// Runs the episodes of `options` (its shard, on its jobs) on `scene`. Honours options.stop: the
// result then holds the trials whose every planner finished, marked interrupted. Throws what an
// episode throws. `progress`, if set, receives the progress bar.
EvalResult run_evaluation(const Scene& scene, const EvalOptions& options, std::ostream* progress = nullptr);

// The JSON document (docs/eval-format.md) and its reader. parse_result throws std::runtime_error
// with a one-line message naming `source` when the text is not an evaluation JSON.
std::string to_json_text(const EvalResult& result);
EvalResult parse_result(const std::string& text, const std::string& source);
// One row per (trial, planner) with a header row.
std::string csv_text(const EvalResult& result);
// The printed table, Table III of the paper and more.
std::string table_text(const EvalResult& result);

// Combines shards: throws std::invalid_argument with a one-line message if they disagree on scene,
// seed, planners or trial count, if one was interrupted, or if they do not cover every trial exactly
// once. `names` (the files, for messages) is parallel to `shards`.
EvalResult merge_results(const std::vector<EvalResult>& shards, const std::vector<std::string>& names);

}  // namespace eval
}  // namespace bc
