#pragma once
// A planner of the registry (naive, ekf, ekf-pf, oracle) driven from an EnvEpisode's observation
// vectors instead of by the episode loop: the Python package's Planner. It is reset from the
// episode's context (the same as `balloon run` gives its planner), takes x(t), o(t) and t from the
// observation, and tells the environment its belief, so that the records and the log of an episode
// it drives are those of `balloon run --planner NAME`.
#include <memory>
#include <string>

#include "app/sim/drive_planner.hpp"
#include "app/sim/env_episode.hpp"
#include "planning/planners/planner_settings.hpp"

namespace bc {

class EnvPlanner {
 public:
  // Throws std::invalid_argument (listing the names) for an unknown planner.
  EnvPlanner(const std::string& name, const Scene& scene, const PlannerSettings& settings);

  const std::string& name() const { return name_; }

  // Follows env's current episode (after its reset). Throws PlannerContextError for a scene the
  // planner cannot plan with.
  void reset(const EnvEpisode& env);

  // The command for the observation `obs` (env.layout()), within the drive's limits; tells env the
  // belief it was chosen with. Throws std::logic_error before reset.
  const Eigen::Vector4d& act(EnvEpisode& env, const double* obs);

  // What it believed and planned at its last act (empty before the first).
  const Belief& belief() const;
  bool acted() const { return plan_.belief != nullptr; }

 private:
  std::string name_;
  std::unique_ptr<DrivePlanner> planner_;
  DrivePlannerInput input_;
  DrivePlan plan_;
  Eigen::Vector4d command_ = Eigen::Vector4d::Zero();
  std::uint64_t episode_ = 0;  // EnvEpisode::episodes() at its reset: the episode it follows
};

}  // namespace bc
