#include "app/sim/env_batch.hpp"

#include <algorithm>
#include <stdexcept>

namespace bc {

EnvBatch::EnvBatch(const Scene& scene, int num_envs, int threads, RewardRule reward) : scene_(scene) {
  if (num_envs < 1) throw std::invalid_argument("num_envs: " + std::to_string(num_envs) + " (expected at least 1)");
  if (threads < 0) throw std::invalid_argument("threads: " + std::to_string(threads) + " (expected 0 or more)");
  if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, num_envs);
  for (int i = 0; i < num_envs; ++i) envs_.push_back(std::make_unique<EnvEpisode>(scene_, EnvSettings{reward, false}));
  seeds_.assign(static_cast<std::size_t>(num_envs), 0);
  // The calling thread is block 0; threads - 1 workers take the others.
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { worker(t); });
}

EnvBatch::~EnvBatch() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void EnvBatch::worker(int index) {
  std::uint64_t seen = 0;
  for (;;) {
    const std::function<void(int)>* job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return quit_ || generation_ != seen; });
      if (quit_) return;
      seen = generation_;
      job = job_;
    }
    const int n = size(), t = threads();
    std::exception_ptr error;
    try {
      for (int i = index * n / t; i < (index + 1) * n / t; ++i) (*job)(i);
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (error && !error_) error_ = error;
      if (--pending_ == 0) done_.notify_one();
    }
  }
}

void EnvBatch::parallel(const std::function<void(int)>& job) {
  const int n = size(), t = threads();
  if (t > 1) {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &job;
    pending_ = t - 1;
    ++generation_;
  }
  wake_.notify_all();
  // An exception (a SimulationError of one world) stops its block; the first is rethrown once all
  // blocks have finished.
  std::exception_ptr error;
  try {
    for (int i = 0; i < n / t; ++i) job(i);
  } catch (...) {
    error = std::current_exception();
  }
  if (t > 1) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return pending_ == 0; });
    if (!error) error = error_;
    error_ = nullptr;
  }
  if (error) std::rethrow_exception(error);
}

void EnvBatch::write(int i, double reward, const BatchOutputs& out) const {
  const EnvEpisode& e = *envs_[static_cast<std::size_t>(i)];
  const World& w = e.episode().world();
  const int m = e.layout().size();
  e.observation(out.observation + static_cast<std::ptrdiff_t>(i) * m);
  out.reward[i] = reward;
  out.terminated[i] = w.done();
  const Vec4 z = w.balloon();
  for (int k = 0; k < 4; ++k) out.balloon[4 * i + k] = z[k];
  out.epsilon[i] = w.distance();
  out.success[i] = w.done() && w.distance() <= scene_.catch_radius;
  out.caught[i] = w.caught_at().has_value();
  out.tick[i] = w.tick();
  out.seed[i] = seeds_[static_cast<std::size_t>(i)];
}

void EnvBatch::reset(std::uint64_t seed, const BatchOutputs& out) {
  const std::function<void(int)> job = [&](int i) {
    seeds_[static_cast<std::size_t>(i)] = seed + static_cast<std::uint64_t>(i);
    envs_[static_cast<std::size_t>(i)]->reset(seeds_[static_cast<std::size_t>(i)], "policy");
    write(i, 0.0, out);
  };
  parallel(job);
  started_ = true;
}

void EnvBatch::step(const double* actions, const BatchOutputs& out) {
  if (!started_) throw std::logic_error("step() before reset()");
  const std::uint64_t n = envs_.size();
  const std::function<void(int)> job = [&](int i) {
    EnvEpisode& e = *envs_[static_cast<std::size_t>(i)];
    double reward = 0.0;
    if (e.done()) {
      seeds_[static_cast<std::size_t>(i)] += n;
      e.reset(seeds_[static_cast<std::size_t>(i)], "policy");
    } else {
      const double* a = actions + 4 * static_cast<std::ptrdiff_t>(i);
      reward = e.step(Eigen::Vector4d(a[0], a[1], a[2], a[3]));
    }
    write(i, reward, out);
  };
  parallel(job);
}

}  // namespace bc
