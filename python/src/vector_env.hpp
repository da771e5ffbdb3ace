#pragma once
// _core.Batch: EnvBatch with numpy arrays in and out (the Python VectorEnv's core). The stepping
// runs without the GIL, on the batch's threads.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "app/sim/env_batch.hpp"
#include "python/src/action.hpp"

namespace bc {

class PyBatch {
 public:
  PyBatch(const Scene& scene, int num_envs, int threads, RewardRule reward) : batch_(scene, num_envs, threads, reward) {}

  int size() const { return batch_.size(); }
  int threads() const { return batch_.threads(); }

  pybind11::tuple reset(std::uint64_t seed) {
    Arrays a(batch_);
    {
      pybind11::gil_scoped_release release;
      batch_.reset(seed, a.out);
    }
    return pybind11::make_tuple(a.observation, a.infos());
  }

  pybind11::tuple step(const pybind11::handle& actions) {
    const auto u = action_array(actions, batch_.size(), "actions");
    Arrays a(batch_);
    {
      pybind11::gil_scoped_release release;
      try {
        batch_.step(u.data(), a.out);
      } catch (const std::logic_error& e) {
        throw ResetNeededError(e.what());
      }
    }
    pybind11::array_t<bool> truncated(batch_.size());
    std::fill(truncated.mutable_data(), truncated.mutable_data() + batch_.size(), false);
    return pybind11::make_tuple(a.observation, a.reward, a.terminated, truncated, a.infos());
  }

 private:
  struct Arrays {
    explicit Arrays(const EnvBatch& b)
        : n(b.size()),
          observation({n, static_cast<pybind11::ssize_t>(b.layout().size())}),
          reward(n), terminated(n), balloon({n, static_cast<pybind11::ssize_t>(4)}), epsilon(n), success(n),
          caught(n), tick(n), seed(n) {
      out.observation = observation.mutable_data();
      out.reward = reward.mutable_data();
      out.terminated = terminated.mutable_data();
      out.balloon = balloon.mutable_data();
      out.epsilon = epsilon.mutable_data();
      out.success = success.mutable_data();
      out.caught = caught.mutable_data();
      out.tick = tick.mutable_data();
      out.seed = seed.mutable_data();
    }
    // Gymnasium's vector infos: each key an array over the environments, with its "_key" mask.
    pybind11::dict infos() const {
      pybind11::dict d;
      pybind11::array_t<bool> all(n);
      std::fill(all.mutable_data(), all.mutable_data() + n, true);
      const std::pair<const char*, pybind11::object> items[] = {
          {"balloon", balloon}, {"epsilon", epsilon}, {"success", success}, {"caught", caught}, {"tick", tick}, {"seed", seed}};
      for (const auto& [key, value] : items) {
        d[key] = value;
        d[(std::string("_") + key).c_str()] = all;
      }
      return d;
    }
    pybind11::ssize_t n;
    pybind11::array_t<double> observation, reward;
    pybind11::array_t<bool> terminated;
    pybind11::array_t<double> balloon, epsilon;
    pybind11::array_t<bool> success, caught;
    pybind11::array_t<std::int64_t> tick;
    pybind11::array_t<std::uint64_t> seed;
    BatchOutputs out;
  };

  EnvBatch batch_;
};

}  // namespace bc
