#include "app/eval/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <ostream>
#include <thread>

#include "app/eval/stats.hpp"
#include "app/sim/episode.hpp"
#include "engine/scene_loader.hpp"

namespace bc {
namespace eval {
namespace {

std::string duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

TrialResult run_one(const Scene& scene, int trial, std::uint64_t seed, const std::string& planner,
                    const PlannerSettings& settings, const RunnerOptions& o) {
  EpisodeOptions eo;
  eo.planner = planner;
  eo.seed = seed;
  eo.planner_settings = settings;
  eo.keep_particles = false;  // nobody draws them here; copying 100s of points per tick is waste
  eo.measure_time = true;
  eo.redraw = o.redraw;
  const auto t0 = std::chrono::steady_clock::now();
  const auto policy = o.policies.find(planner);
  const EpisodeSummary s = policy != o.policies.end() ? policy->second(scene, eo) : run_episode(scene, eo);
  const auto t1 = std::chrono::steady_clock::now();
  TrialResult r;
  r.trial = trial;
  r.seed = seed;
  r.planner = planner;
  r.eps = s.epsilon;
  r.success = s.success;
  r.caught_at = s.caught_at;
  r.contacts = s.contacts;
  r.nees_mean = s.nees_mean;
  r.observations_rejected = s.observations_rejected;
  const auto ticks = calibration_ticks(scene.ticks());
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    const auto i = static_cast<std::size_t>(ticks[k]);
    if (i < s.p_catch.size() && std::isfinite(s.p_catch[i])) r.p_catch[k] = s.p_catch[i];
  }
  r.tick_ms_median = s.tick_ms_median;
  r.tick_ms_p99 = s.tick_ms_p99;
  r.episode_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  return r;
}

void draw_progress(std::ostream& os, int done, int total, double elapsed_s, bool stopping) {
  constexpr int kWidth = 30;
  const double frac = total > 0 ? static_cast<double>(done) / total : 1.0;
  const int filled = static_cast<int>(std::floor(frac * kWidth));
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : kNaN;
  char buf[200];
  std::snprintf(buf, sizeof buf, "\reval [%s%s] %3d%%  %d/%d episodes  %.1f ep/s  %s %s%s",
                std::string(static_cast<std::size_t>(filled), '#').c_str(),
                std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(),
                static_cast<int>(std::floor(100.0 * frac)), done, total, rate,
                done >= total ? "elapsed" : "ETA", done >= total ? duration_text(elapsed_s).c_str() : duration_text(eta).c_str(),
                stopping ? "  (stopping: finishing the episodes in flight)" : "          ");
  os << buf << std::flush;
}

}  // namespace

std::vector<int> shard_trials(int trials, int index, int count) {
  std::vector<int> v;
  if (count < 1 || index < 0 || index >= count) return v;
  for (int i = index; i < trials; i += count) v.push_back(i);
  return v;
}

EvalResult run_evaluation(const Scene& scene, const RunnerOptions& o, std::ostream* progress) {
  EvalResult r;
  r.scene = scene.name;
  r.scene_file = scene.source;
  r.scene_yaml = scene_to_yaml(scene);
  r.dt = scene.dt;
  r.ticks = scene.ticks();
  r.catch_radius = scene.catch_radius;
  r.seed = o.seed;
  r.trials = o.trials;
  r.planners = o.planners;
  r.settings = o.settings;
  r.redraw = o.redraw;
  const PlannerSettings settings = planner_settings(o.settings);
  r.shard_index = o.shard_index;
  r.shard_count = o.shard_count;

  const std::vector<int> trials = shard_trials(o.trials, o.shard_index, o.shard_count);
  const std::size_t P = o.planners.size();
  const std::size_t total = trials.size() * P;
  // Item k = (trials[k / P], planners[k % P]): trial-major, so that the items done when a stop
  // arrives are a prefix and all but the last few trials have every planner.
  std::vector<TrialResult> results(total);
  unsigned hw = std::thread::hardware_concurrency();
  int jobs = o.jobs > 0 ? o.jobs : static_cast<int>(hw > 0 ? hw : 1);
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(total, 1))));
  r.jobs = jobs;

  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::condition_variable cv;
  std::exception_ptr error;
  int done = 0, running = jobs;
  auto stopped = [&] { return o.stop != nullptr && o.stop->load(); };

  auto worker = [&] {
    for (;;) {
      // Every index fetched is run to the end, so the finished items are exactly [0, next).
      if (failed.load() || stopped()) break;
      const std::size_t k = next.fetch_add(1);
      if (k >= total) break;
      const int trial = trials[k / P];
      try {
        results[k] = run_one(scene, trial, o.seed + static_cast<std::uint64_t>(trial), o.planners[k % P], settings, o);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
        break;
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (o.on_episode) o.on_episode(done, static_cast<int>(total));
      cv.notify_all();
    }
    std::lock_guard<std::mutex> lock(mutex);
    --running;
    cv.notify_all();
  };

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(jobs));
  for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
  {
    std::unique_lock<std::mutex> lock(mutex);
    auto last_draw = t0 - std::chrono::seconds(1);
    while (running > 0) {
      cv.wait_for(lock, std::chrono::milliseconds(200));
      const auto now = std::chrono::steady_clock::now();
      if (progress && now - last_draw >= std::chrono::milliseconds(200)) {
        draw_progress(*progress, done, static_cast<int>(total), std::chrono::duration<double>(now - t0).count(),
                      stopped());
        last_draw = now;
      }
    }
  }
  for (auto& t : pool) t.join();
  const auto t1 = std::chrono::steady_clock::now();
  r.wall_seconds = std::chrono::duration<double>(t1 - t0).count();
  if (progress) {
    draw_progress(*progress, done, static_cast<int>(total), r.wall_seconds, false);
    *progress << "\n" << std::flush;
  }
  if (error) std::rethrow_exception(error);

  const std::size_t finished = std::min(next.load(), total);
  const std::size_t complete_trials = finished / P;
  r.interrupted = complete_trials < trials.size();
  results.resize(complete_trials * P);
  r.detail = std::move(results);
  return r;
}

}  // namespace eval
}  // namespace bc
