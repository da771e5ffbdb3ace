// balloon_catch._core: the environment, the planners and the scenes, over bc_sim (no OpenCV, so that
// `import balloon_catch` stays quick; drawing and video live in _render, loaded on first use).
// The stepping logic is app/sim's (EnvEpisode, EnvPlanner); this file converts arguments and
// results, and turns C++ errors into Python's.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "app/recorder.hpp"
#include "app/sim/env_episode.hpp"
#include "app/sim/env_planner.hpp"
#include "app/sim/output_files.hpp"
#include "app/sim/planner_overrides.hpp"
#include "engine/scene_loader.hpp"
#include "planning/planners/planner_context.hpp"
#include "planning/planners/registry.hpp"
#include "python/src/action.hpp"
#include "app/io/text.hpp"
#include "python/src/vector_env.hpp"

namespace py = pybind11;
using namespace bc;

namespace {

py::array_t<double> vector_array(const double* data, py::ssize_t n) {
  py::array_t<double> a(n);
  std::copy(data, data + n, a.mutable_data());
  return a;
}

template <class Matrix>
py::array_t<double> matrix_array(const Matrix& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto v = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v(i, j) = m(i, j);
  return a;
}

py::array_t<double> points_array(const std::vector<Vec2>& p) {
  py::array_t<double> a({static_cast<py::ssize_t>(p.size()), static_cast<py::ssize_t>(2)});
  auto v = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < p.size(); ++i) {
    v(i, 0) = p[i].x();
    v(i, 1) = p[i].y();
  }
  return a;
}

RewardRule reward_rule(const std::string& name) {
  if (name == "sparse") return RewardRule::kSparse;
  if (name == "dense") return RewardRule::kDense;
  throw py::value_error("reward: '" + name + "' (expected 'sparse' or 'dense')");
}

std::vector<SettingOverride> overrides_from(const py::dict& settings) {
  std::vector<std::string> items;
  for (const auto& kv : settings) {
    items.push_back(py::str(kv.first).cast<std::string>() + "=" + py::str(kv.second).cast<std::string>());
  }
  std::vector<SettingOverride> out;
  if (auto problem = parse_overrides(items, out)) throw py::value_error("settings: " + *problem);
  return out;
}

// The environment core: an EnvEpisode and, when asked, its JSON Lines log (the `balloon run --log`
// format, written under a temporary name and renamed when the episode ends).
class Env {
 public:
  Env(const Scene& scene, const std::string& reward) : episode_(scene, EnvSettings{reward_rule(reward), false}) {}

  EnvEpisode& episode() { return episode_; }
  const Scene& scene() const { return episode_.scene(); }

  void reset(std::uint64_t seed, const std::string& planner, bool keep_particles) {
    finish_log(/*interrupted=*/true);
    episode_.settings().keep_particles = keep_particles;
    episode_.reset(seed, planner);
  }

  // Starts the log of the episode just reset.
  void start_log(const std::string& path, const std::string& settings_json, bool particles) {
    finish_log(true);
    if (auto p = output_problem(path, /*force=*/true)) throw py::value_error("log: " + *p);
    remove_stale_partials(path);
    log_file_ = std::make_unique<PendingFile>(path);
    RecordingHeader h;
    h.command = "run";
    h.scene = episode_.scene();
    h.planner = episode_.episode().planner_name();
    h.planner_settings_json = settings_json;
    h.seed = episode_.episode().world().seed();
    h.phi_told = episode_.episode().world().phi_told();
    h.phi_true = episode_.episode().world().phi_true();
    h.particles = particles;
    log_ = std::make_unique<LogWriter>(log_file_->temp_path(), h);
  }

  // Ends the log of an unfinished episode as `balloon run` ends an interrupted one.
  void finish_log(bool interrupted) {
    if (!log_) return;
    std::unique_ptr<LogWriter> log = std::move(log_);
    std::unique_ptr<PendingFile> file = std::move(log_file_);
    log->write(episode_.final_record());
    EpisodeSummary s = episode_.summary();
    s.interrupted = interrupted;
    log->write_summary(s);
    log->close();
    file->commit();
  }

  py::array_t<double> observation() const {
    py::array_t<double> obs(episode_.layout().size());
    episode_.observation(obs.mutable_data());
    return obs;
  }

  py::dict info() const {
    // Built through the C API with keys interned once (and kept for the process's life): a step's
    // dict is a good part of its cost in Python.
    static PyObject* const keys[] = {PyUnicode_InternFromString("balloon"), PyUnicode_InternFromString("epsilon"),
                                     PyUnicode_InternFromString("success"), PyUnicode_InternFromString("caught"),
                                     PyUnicode_InternFromString("tick"), PyUnicode_InternFromString("observation_lost")};
    const World& w = episode_.episode().world();
    const Vec4 z = w.balloon();
    const double eps = w.distance();
    py::dict d;
    const py::object values[] = {vector_array(z.data(), 4), py::float_(eps),
                                 py::bool_(w.done() && eps <= episode_.scene().catch_radius),
                                 py::bool_(w.caught_at().has_value()), py::int_(w.tick()), lost_word()};
    for (int i = 0; i < 6; ++i) {
      if (PyDict_SetItem(d.ptr(), keys[i], values[i].ptr()) != 0) throw py::error_already_set();
    }
    return d;
  }

  // None while the observation in obs is one; else why the sensor gave none ("dropout", "occlusion").
  py::object lost_word() const {
    const ObservationLoss loss = episode_.episode().observation_lost();
    if (loss == ObservationLoss::kNone) return py::none();
    return py::str(observation_loss_name(loss));
  }

  py::tuple step(const py::handle& action) {
    const Eigen::Vector4d u = action_from(action);
    double reward;
    try {
      reward = episode_.step(u);
    } catch (const std::logic_error& e) {
      throw ResetNeededError(e.what());
    }
    if (log_) {
      log_->write(episode_.last_record());
      if (episode_.done()) finish_log(false);
    }
    return py::make_tuple(observation(), reward, episode_.done(), false, info());
  }

 private:
  EnvEpisode episode_;
  std::unique_ptr<PendingFile> log_file_;
  std::unique_ptr<LogWriter> log_;
};

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "balloon_catch's C++ core: the environment, the planners and the scenes (docs/python.md)";

  static py::exception<SceneError> scene_error(m, "SceneError", PyExc_ValueError);
  static py::exception<ResetNeededError> reset_needed(m, "ResetNeeded", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SceneError& e) {
      scene_error(one_line(e.what()).c_str());
    } catch (const ResetNeededError& e) {
      reset_needed(e.what());
    } catch (const PlannerContextError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const SimulationError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  m.def("program_version", [] { return std::string(program_version()); });
  m.def("planner_names", [] { return planner_names(); });

  py::class_<Scene>(m, "Scene", "A loaded scene (docs/scene-format.md)")
      .def_readonly("name", &Scene::name)
      .def_readonly("source", &Scene::source)
      .def_readonly("dt", &Scene::dt)
      .def_readonly("duration", &Scene::duration)
      .def_readonly("catch_radius", &Scene::catch_radius)
      .def_property_readonly("ticks", &Scene::ticks)
      .def_property_readonly("world_size", [](const Scene& s) { return py::make_tuple(s.world_size.x(), s.world_size.y()); })
      .def_property_readonly("drive", [](const Scene& s) {
        return std::string(s.robot.drive == Drive::kDifferential ? "differential" : "holonomic");
      })
      .def_property_readonly("robot_states", [](const Scene& s) { return robot_state_size(s.robot.drive); })
      .def_property_readonly("control_limit", [](const Scene& s) {
        const Eigen::Vector4d lim = with_robot_model(s.robot, s.dt, [](const auto& model) {
          return Eigen::Vector4d(model.control_limit());
        });
        return vector_array(lim.data(), 4);
      })
      .def("to_yaml", [](const Scene& s) { return scene_to_yaml(s); })
      .def("__repr__", [](const Scene& s) { return "<balloon_catch.Scene '" + s.name + "'>"; });
  m.def("load_scene", &load_scene, py::arg("path"), "Reads a scene file; raises SceneError (FILE:LINE:COL: ...)");
  m.def("parse_scene", &parse_scene, py::arg("text"), py::arg("source_name"));

  py::class_<TickRecord>(m, "TickRecord", "One tick's record: the data of a log line")
      .def_readonly("tick", &TickRecord::tick)
      .def_readonly("planner", &TickRecord::planner)
      .def_readonly("mode", &TickRecord::mode)
      .def_property_readonly("balloon", [](const TickRecord& r) { return vector_array(r.balloon.data(), 4); })
      .def_property_readonly("control", [](const TickRecord& r) { return vector_array(r.control.data(), 4); })
      .def("to_json", [](const TickRecord& r, bool particles) { return tick_line(r, particles); },
           py::arg("particles") = false);

  py::class_<Env>(m, "Env")
      .def(py::init<const Scene&, const std::string&>(), py::arg("scene"), py::arg("reward") = "sparse")
      .def("reset", &Env::reset, py::arg("seed"), py::arg("planner"), py::arg("keep_particles"))
      .def("step", &Env::step, py::arg("action"))
      .def("observation", &Env::observation)
      .def("info", &Env::info)
      .def("start_log", &Env::start_log, py::arg("path"), py::arg("settings_json"), py::arg("particles"))
      .def("finish_log", &Env::finish_log, py::arg("interrupted"))
      .def_property_readonly("scene", &Env::scene, py::return_value_policy::reference_internal)
      .def_property_readonly("started", [](Env& e) { return e.episode().started(); })
      .def_property_readonly("done", [](Env& e) { return e.episode().done(); })
      .def_property_readonly("tick", [](Env& e) { return e.episode().tick(); })
      .def_property_readonly("caught_at", [](Env& e) { return e.episode().episode().world().caught_at(); })
      .def_property_readonly("observation_size", [](Env& e) { return e.episode().layout().size(); })
      .def("last_record", [](Env& e) { return e.episode().last_record(); })
      .def("final_record", [](Env& e) { return e.episode().final_record(); })
      .def("current_record", [](Env& e) { return e.episode().current_record(); })
      .def("summary_json", [](Env& e) { return summary_json(e.episode().summary()); });

  py::class_<EnvPlanner>(m, "Planner")
      .def(py::init([](const std::string& name, const Scene& scene, const py::dict& settings) {
             const std::vector<SettingOverride> o = overrides_from(settings);
             try {
               return std::make_unique<EnvPlanner>(name, scene, planner_settings(o));
             } catch (const std::invalid_argument& e) {
               throw py::value_error(e.what());
             }
           }),
           py::arg("name"), py::arg("scene"), py::arg("settings") = py::dict())
      .def_property_readonly("name", &EnvPlanner::name)
      .def("reset", [](EnvPlanner& p, Env& env) { p.reset(env.episode()); })
      .def("act",
           [](EnvPlanner& p, Env& env, const py::array_t<double, py::array::c_style | py::array::forcecast>& obs) {
             if (obs.ndim() != 1 || obs.shape(0) != env.episode().layout().size())
               throw py::value_error("observation: expected shape (" + std::to_string(env.episode().layout().size()) + ",)");
             const Eigen::Vector4d& u = p.act(env.episode(), obs.data());
             return vector_array(u.data(), 4);
           })
      .def_property_readonly("acted", &EnvPlanner::acted)
      .def_property_readonly("has_estimate", [](const EnvPlanner& p) { return p.belief().has_estimate; })
      .def_property_readonly("p_catch", [](const EnvPlanner& p) -> py::object {
        if (!p.belief().p_catch) return py::none();
        return py::float_(*p.belief().p_catch);
      })
      .def_property_readonly("estimate", [](const EnvPlanner& p) { return vector_array(p.belief().estimate.data(), 4); })
      .def_property_readonly("covariance", [](const EnvPlanner& p) { return matrix_array(p.belief().cov); })
      .def_property_readonly("goal", [](const EnvPlanner& p) { return vector_array(p.belief().goal.data(), 2); })
      .def_property_readonly("goal_covariance", [](const EnvPlanner& p) { return matrix_array(p.belief().goal_cov); })
      .def_property_readonly("particles", [](const EnvPlanner& p) { return points_array(p.belief().particles); })
      .def_property_readonly("plan", [](const EnvPlanner& p) { return points_array(p.belief().ee_path); })
      .def_property_readonly("observation_rejected", [](const EnvPlanner& p) { return p.belief().observation_rejected; })
      .def_property_readonly("solver_converged", [](const EnvPlanner& p) { return p.belief().solver_converged; });

  py::class_<PyBatch>(m, "Batch")
      .def(py::init([](const Scene& scene, int num_envs, int threads, const std::string& reward) {
             try {
               return std::make_unique<PyBatch>(scene, num_envs, threads, reward_rule(reward));
             } catch (const std::invalid_argument& e) {
               throw py::value_error(e.what());
             }
           }),
           py::arg("scene"), py::arg("num_envs"), py::arg("threads") = 0, py::arg("reward") = "sparse")
      .def_property_readonly("num_envs", &PyBatch::size)
      .def_property_readonly("threads", &PyBatch::threads)
      .def("reset", &PyBatch::reset, py::arg("seed"))
      .def("step", &PyBatch::step, py::arg("actions"));

  m.def("overrides_json", [](const py::dict& settings) { return overrides_json(overrides_from(settings)); });

}
