#include "planning/planners/goal_reacher.hpp"

#include <algorithm>

namespace bc {

IlqrSettings GoalReacherSettings::default_ilqr_settings() {
  IlqrSettings s;
  s.max_solve_time = 0.0;
  // The plan is solved again every tick from the last one, so a few iterations a tick suffice: with
  // 10 instead of 50 an ekf-pf episode took 43 ms instead of 117 ms and caught as often, with 7 and
  // then 5 (the last 20 ticks keep end_iterations) less again for as many catches (docs/method.md).
  s.max_iterations = 5;
  // 6 in 10 accepted steps are shorter than alpha = 1 (a third of them 1/16 or less), and halving
  // took 3.2 rollouts per accepted step: interpolating cuts an ekf-pf episode's CPU time by a
  // quarter, with as many catches on 2000 development trials (docs/benchmarks.md).
  s.line_search_interpolate = true;
  return s;
}

ArmCostSettings GoalReacherSettings::default_cost_settings() {
  ArmCostSettings s;
  // The observation noise is 20 % of the base's distance to the balloon, and at the catch that
  // distance is the arm's extension: a fully stretched arm (1 m) sees the balloon it catches with
  // sigma 0.2 m per axis, one held to 0.6 m with 0.12 m. The last second's estimate is what decides
  // a catch in gusts (docs/results.md).
  s.w_reach = 10.0;
  s.reach_max = 0.6;
  return s;
}

MultiStartSettings GoalReacherSettings::default_multistart() {
  MultiStartSettings m;
  // Restarts every 5 ticks with 5-iteration candidates cost what every 10 with 10 did, and find
  // the better basin twice as often (docs/method.md).
  m.candidate_iterations = 5;
  return m;
}

template <class Robot>
GoalReacher<Robot>::GoalReacher(const GoalReacherSettings& settings) : settings_(settings) {}

template <class Robot>
void GoalReacher<Robot>::reset(const PlannerContext& context) {
  ticks_ = context.ticks;
  const int max_horizon = std::max(context.ticks, 1);
  solver_.reset();
  problem_.reset();
  cost_.reset();
  robot_ = Robot(context.robot, context.dt);
  cost_ = std::make_unique<ArmCost<Robot>>(robot_, settings_.cost, context.map.obstacles, context.map.world_size,
                                           max_horizon);
  const Control limit = robot_.control_limit();
  problem_ = std::make_unique<Problem<Robot>>(Problem<Robot>{robot_, cost_->cost(), -limit, limit});
  solver_ = std::make_unique<Ilqr<Robot>>(*problem_, settings_.ilqr, max_horizon);
  balloon_margin_ = context.robot.base_radius + context.map.balloon_radius + settings_.balloon_clearance;
  arm_margin_ = settings_.arm_clearance < 0.0 ? 0.0 : context.map.balloon_radius + 0.5 * kLinkWidth + settings_.arm_clearance;
  plan_.clear();
  plan_.reserve(static_cast<std::size_t>(max_horizon));
  failures_ = 0;
}

template <class Robot>
typename GoalReacher<Robot>::Control GoalReacher<Robot>::act(int tick, const State& x, const Vec2& goal,
                                                             Belief& belief, const std::vector<Vec2>* balloon_path) {
  const int horizon = std::max(ticks_ - tick, 1);
  if (balloon_path && settings_.balloon_weight > 0.0) {
    cost_->moving_disc().set(*balloon_path, balloon_margin_, settings_.balloon_weight, arm_margin_);
  } else {
    cost_->moving_disc().clear();
  }
  cost_->goal().set_goal(goal);
  // The previous plan started one tick ago: drop its first control.
  if (!plan_.empty()) shift_plan(plan_, horizon);
  const bool end = horizon <= settings_.end_ticks;
  solver_->set_max_iterations(end ? settings_.end_iterations : settings_.ilqr.max_iterations);
  const int every = end ? settings_.end_restart_every : settings_.restart_every;
  const bool restart = every > 0 && tick % every == 0;
  MultiStartSettings multistart = settings_.multistart;
  if (end) multistart.detours = settings_.end_detours;
  const auto guess = [&](int i, std::vector<Control>& out) {
    if constexpr (Robot::kDrive == Drive::kDifferential) {
      // The arm unfolded to the cost's bound: a base driven to a folded arm's target would stand
      // where the balloon is predicted at T, against the moving disc's hinge, and a few iterations
      // from there found no plan (docs/results.md).
      reach_guess(robot_, x, goal, horizon, multistart_offset(multistart, i), out, settings_.cost.reach_max);
    } else {
      reach_guess(robot_, x, goal, horizon, multistart_offset(multistart, i), out);
    }
  };
  const IlqrResult& r =
      restart ? solver_->solve_multistart(x, horizon, plan_, multistart_candidates(multistart),
                                          multistart.candidate_iterations, guess)
              : solver_->solve(x, horizon, plan_);
  belief.solver_iterations = r.iterations;
  belief.solver_converged = r.converged;
  belief.solver_failed = r.failed;
  belief.plan_cost = r.cost;
  belief.ee_path.clear();
  if (r.failed) {
    // Keep the previous plan (already shifted); with none, brake.
    ++failures_;
    if (plan_.empty()) brake_plan(robot_, x, horizon, plan_);
    final_state_ = x;
  } else {
    plan_.assign(solver_->controls().begin(), solver_->controls().end());
    const std::vector<State>& states = solver_->states();
    final_state_ = states.back();
    for (std::size_t t = 1; t < states.size(); ++t) belief.ee_path.push_back(robot_.end_effector(states[t]));
  }
  belief.goal = goal;
  return plan_.front();
}

template class GoalReacher<HolonomicArm>;
template class GoalReacher<DifferentialArm>;

}  // namespace bc
