// balloon_catch._eval: `balloon eval`'s runner (app/eval) from Python, over bc_eval_core (no plot, so
// no OpenCV); a module of its own, imported on the first evaluate(). A planner of
// the registry runs as in `balloon eval`; a Python policy runs through the runner's policy hook, its
// episodes on the worker threads and its calls under the GIL. Ctrl-C stops the runner (the episodes
// in flight finish or stop at their next tick) and raises KeyboardInterrupt.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "app/eval/result_json.hpp"
#include "app/eval/runner.hpp"
#include "app/sim/env_episode.hpp"
#include "app/sim/planner_overrides.hpp"
#include "python/src/action.hpp"

namespace py = pybind11;
using namespace bc;

namespace {

struct Stopped : std::runtime_error {
  Stopped() : std::runtime_error("interrupted") {}
};

// policies: name -> a callable (trial, seed) -> policy (obs -> action), called under the GIL.
std::string evaluate(const Scene& scene, const std::vector<std::string>& planners, const py::dict& policies, int trials,
                     std::uint64_t seed, int jobs, const std::vector<std::string>& settings,
                     const std::optional<std::pair<int, std::uint64_t>>& redraw) {
  // pybind11 loads numpy's C API on first use, behind a function-local static: a worker thread
  // doing so would import numpy while another waits on that static holding the GIL (a deadlock).
  // So the main thread loads it first.
  py::array_t<double> numpy_loaded(1);
  eval::RunnerOptions o;
  o.planners = planners;
  o.trials = trials;
  o.seed = seed;
  o.jobs = jobs;
  if (auto p = parse_overrides(settings, o.settings)) throw py::value_error("settings: " + *p);
  if (redraw) {
    o.redraw = NoiseRedraw{redraw->first, redraw->second};
    if (const auto p = redraw_problem(*o.redraw, scene.ticks())) throw py::value_error("redraw: " + *p);
  }
  std::atomic<bool> stop{false};
  o.stop = &stop;
  for (const auto& kv : policies) {
    const std::string name = py::str(kv.first);
    py::object make = py::reinterpret_borrow<py::object>(kv.second);
    o.policies[name] = [make, name, seed, &stop](const Scene& s, const EpisodeOptions& eo) {
      // The policy of this trial; released under the GIL however the episode ends.
      struct Held {
        py::object policy;
        ~Held() {
          py::gil_scoped_acquire gil;
          policy = py::object();
        }
      } held;
      {
        py::gil_scoped_acquire gil;
        held.policy = make(eo.seed - seed, eo.seed);
      }
      auto act = [&](const double* obs, int n) {
        if (stop.load()) throw Stopped();
        py::gil_scoped_acquire gil;
        py::array_t<double> observation(n);
        std::copy(obs, obs + n, observation.mutable_data());
        return action_from(held.policy(observation));
      };
      return run_policy_episode(s, eo.seed, name, act, eo.redraw);
    };
  }

  eval::EvalResult result;
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable cv;
  bool finished = false;
  std::thread runner;
  {
    py::gil_scoped_release release;
    runner = std::thread([&] {
      try {
        result = eval::run_evaluation(scene, o);
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex);
      finished = true;
      cv.notify_all();
    });
  }
  bool interrupted = false;
  for (;;) {
    {
      py::gil_scoped_release release;
      std::unique_lock<std::mutex> lock(mutex);
      cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return finished; });
      if (finished) break;
    }
    if (!interrupted && PyErr_CheckSignals() != 0) {
      // KeyboardInterrupt is set: stop the runner and wait for the episodes in flight.
      interrupted = true;
      stop = true;
    }
  }
  {
    py::gil_scoped_release release;
    runner.join();
  }
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
  return eval::to_json_text(result);
}

}  // namespace

PYBIND11_MODULE(_eval, m) {
  m.doc() = "balloon_catch's evaluation runner (balloon eval), loaded on the first evaluate()";
  py::module_::import("balloon_catch._core");  // registers Scene
  m.def("evaluate", &evaluate, py::arg("scene"), py::arg("planners"), py::arg("policies"), py::arg("trials"),
        py::arg("seed"), py::arg("jobs"), py::arg("settings"), py::arg("redraw"));
}
