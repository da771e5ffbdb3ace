#pragma once
// Many EnvEpisodes of one scene stepped together on a pool of threads: the Python package's
// VectorEnv (docs/python.md). Each environment is its own episode, written at its own index, so the
// results do not depend on the number of threads. Autoreset is Gymnasium's "next step" rule: the
// step after an environment's episode ended starts its next episode (ignoring that action) and
// returns its first observation, with reward 0 and not terminated. Environment i of reset(seed = S)
// runs seed S + i, and its k-th episode after that seed S + i + k N (N environments): no two
// environments ever share a seed.
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "app/sim/env_episode.hpp"

namespace bc {

// Where one batched step writes, each array of num_envs rows (observation rows layout().size()).
struct BatchOutputs {
  double* observation = nullptr;
  double* reward = nullptr;
  bool* terminated = nullptr;
  double* balloon = nullptr;   // 4 per row: the true state
  double* epsilon = nullptr;
  bool* success = nullptr;
  bool* caught = nullptr;
  std::int64_t* tick = nullptr;
  std::uint64_t* seed = nullptr;
};

class EnvBatch {
 public:
  // threads: 0 for std::thread::hardware_concurrency(); at most num_envs are used.
  EnvBatch(const Scene& scene, int num_envs, int threads, RewardRule reward);
  ~EnvBatch();
  EnvBatch(const EnvBatch&) = delete;
  EnvBatch& operator=(const EnvBatch&) = delete;

  int size() const { return static_cast<int>(envs_.size()); }
  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  const ObservationLayout& layout() const { return envs_.front()->layout(); }

  // Starts environment i on seed + i and writes the first observations (rewards 0).
  void reset(std::uint64_t seed, const BatchOutputs& out);
  // Steps every environment with its row of `actions` (num_envs x 4, clamped to the limits), or
  // starts its next episode if its last one ended. Throws std::logic_error before reset.
  void step(const double* actions, const BatchOutputs& out);

 private:
  void write(int i, double reward, const BatchOutputs& out) const;
  // Runs job(i) for every environment, split in contiguous blocks over the threads.
  void parallel(const std::function<void(int)>& job);
  void worker(int index);

  Scene scene_;
  std::vector<std::unique_ptr<EnvEpisode>> envs_;
  std::vector<std::uint64_t> seeds_;
  bool started_ = false;

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* job_ = nullptr;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  std::exception_ptr error_;  // a worker's, for parallel() to rethrow
  bool quit_ = false;
};

}  // namespace bc
