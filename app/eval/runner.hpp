#pragma once
// The runner of `balloon eval` (docs/evaluation.md): many seeded, paired trials of several planners
// on a pool of threads. Trial i runs every planner on seed S + i, so the planners meet the same start,
// observation noise and turbulence (the world draws each from its own stream of the seed): a paired
// design.
//
// Reproducibility: every work item (trial, planner) is an independent episode whose result is
// written at its own index, so every field except the timing ones (tick_ms_*, episode_ms,
// episodes_per_second, wall_seconds) is bit-identical for any `jobs` and any sharding.
#include <atomic>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "app/eval/result.hpp"
#include "app/sim/episode.hpp"
#include "engine/scene.hpp"
#include "planning/planners/planner_settings.hpp"

namespace bc {
namespace eval {

// Which trials run, and how.
struct RunnerOptions {
  std::vector<std::string> planners = {"naive", "ekf", "ekf-pf", "oracle"};  // names of planner_names()
  int trials = 100;                  // N; trial i = 0..N-1 uses seed + i
  std::uint64_t seed = 1;            // S (S + i wraps modulo 2^64)
  std::vector<SettingOverride> settings;  // --set: the planners' settings that differ from the defaults
  int jobs = 0;                      // worker threads; 0: std::thread::hardware_concurrency()
  int shard_index = 0;               // I of --shard I/N, 0-based: this run does trials i with i % N == I
  int shard_count = 1;               // N of --shard I/N
  std::optional<NoiseRedraw> redraw; // --redraw K:D: every episode's noise redrawn from tick K (draw D)
  const std::atomic<bool>* stop = nullptr;  // raised by SIGINT: finish the episodes in flight, then stop
  // Policies of the caller's (the Python package's evaluate): the episode of a planner name found
  // here is run by its function, given the scene and the episode's options (planner name, seed,
  // settings), instead of by run_episode. Called from the worker threads, concurrently.
  std::map<std::string, std::function<EpisodeSummary(const Scene&, const EpisodeOptions&)>> policies;
  // Test hook: called (serialised, from a worker thread) after each episode with the count done so far.
  std::function<void(int done, int total)> on_episode;
};

// The trials of shard I/N out of `trials`, ascending: i with i % N == I (round robin, so every shard
// gets the same mix of early and late seeds and the shards' sizes differ by at most one).
std::vector<int> shard_trials(int trials, int index, int count);

// Runs the episodes of `options` (its shard, on its jobs) on `scene`. Honours options.stop: the
// result then holds the trials whose every planner finished, marked interrupted. Throws what an
// episode throws. `progress`, if set, receives the progress bar.
EvalResult run_evaluation(const Scene& scene, const RunnerOptions& options, std::ostream* progress = nullptr);

}  // namespace eval
}  // namespace bc
