#include "app/sim/env_planner.hpp"

#include <chrono>
#include <stdexcept>

namespace bc {

EnvPlanner::EnvPlanner(const std::string& name, const Scene& scene, const PlannerSettings& settings)
    : name_(name), planner_(make_drive_planner(scene.robot, scene.dt, name, settings, {})) {}

void EnvPlanner::reset(const EnvEpisode& env) {
  if (!env.started()) throw std::logic_error("Planner.reset: the environment has not been reset");
  planner_->reset(env.episode().planner_context());
  episode_ = env.episodes();
  plan_ = DrivePlan{};
}

const Eigen::Vector4d& EnvPlanner::act(EnvEpisode& env, const double* obs) {
  if (!env.started() || episode_ != env.episodes())
    throw std::logic_error("Planner.act: the planner does not follow this episode (reset it after the environment)");
  const Scene& s = env.scene();
  input_from_observation(obs, env.layout(), s.ticks(), s.dt, input_);
  input_.truth.reset();
  if (planner_->needs_truth()) input_.truth = env.input().truth;
  const auto t0 = std::chrono::steady_clock::now();
  plan_ = planner_->plan(input_);
  const auto t1 = std::chrono::steady_clock::now();
  command_ = planner_->clamp(plan_.command);
  env.set_belief(plan_.belief, std::chrono::duration<double, std::milli>(t1 - t0).count(), command_);
  return command_;
}

const Belief& EnvPlanner::belief() const {
  static const Belief kNone;
  return plan_.belief ? *plan_.belief : kNone;
}

}  // namespace bc
