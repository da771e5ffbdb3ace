#include "planning/planners/goal_reacher.hpp"

#include <algorithm>

namespace bc {

IlqrSettings GoalReacherSettings::default_ilqr_settings() {
  IlqrSettings s;
  s.max_solve_time = 0.0;
  // The plan is solved again every tick from the last one, so a few iterations a tick suffice: with
  // 10 instead of 50 an ekf-pf episode took 43 ms instead of 117 ms and caught as often (paper seeds
  // 1-200: 100 % vs 98 %; gusty: 87.5 % vs 87.0 %), and with 7 another 25 % less for as many again
  // (gusty seeds 1-500: ekf-pf 88.8 % vs 88.6 %, oracle 96.0 % vs 94.4 %), and with 5 (the last
  // 20 ticks keep end_iterations) the median tick 22 % less for as many again (gusty seeds
  // 30001-32000 and 40001-42000: ekf-pf 93.65 % vs 94.0 %, oracle 97.75 % vs 97.85 %; docs/method.md).
  s.max_iterations = 5;
  // The observation noise is 20 % of the base's distance to the balloon, and at the catch that
  // distance is the arm's extension: a fully stretched arm (1 m) sees the balloon it catches with
  // sigma 0.2 m per axis, one held to 0.6 m with 0.12 m. The last second's estimate is what decides
  // a catch in gusts (docs/results.md).
  s.cost.w_reach = 10.0;
  s.cost.reach_max = 0.6;
  return s;
}

MultiStartSettings GoalReacherSettings::default_multistart() {
  MultiStartSettings m;
  // Restarts every 5 ticks with 5-iteration candidates cost what every 10 with 10 did, and find
  // the better basin twice as often (docs/method.md).
  m.candidate_iterations = 5;
  return m;
}

GoalReacher::GoalReacher(const GoalReacherSettings& settings) : settings_(settings) {}

void GoalReacher::reset(const PlannerContext& context) {
  ticks_ = context.ticks;
  dt_ = context.dt;
  robot_ = context.robot;
  IlqrSettings ilqr = settings_.ilqr;
  ilqr.dt = context.dt;
  solver_ = std::make_unique<IlqrSolver>(context.robot, context.map.obstacles, context.map.world_size, ilqr,
                                         std::max(context.ticks, 1));
  balloon_margin_ = context.robot.base_radius + context.map.balloon_radius + settings_.balloon_clearance;
  arm_margin_ = settings_.arm_clearance < 0.0 ? 0.0 : context.map.balloon_radius + 0.5 * kLinkWidth + settings_.arm_clearance;
  plan_.clear();
  plan_.reserve(static_cast<std::size_t>(std::max(context.ticks, 1)));
  failures_ = 0;
}

void GoalReacher::brake_plan(const Vec8& x, int horizon) {
  // Per axis the largest deceleration the limits allow, until the velocity is zero.
  Vec4 v = x.tail<4>();
  plan_.assign(static_cast<std::size_t>(horizon), Vec4::Zero());
  for (Vec4& u : plan_) {
    u = clamp_control(robot_, -v / dt_);
    v += u * dt_;
  }
}

Vec4 GoalReacher::act(int tick, const Vec8& x, const Vec2& goal, PlanDebug& debug,
                      const std::vector<Vec2>* balloon_path) {
  const int horizon = std::max(ticks_ - tick, 1);
  if (balloon_path && settings_.balloon_weight > 0.0) {
    solver_->set_moving_obstacle(*balloon_path, balloon_margin_, settings_.balloon_weight, arm_margin_);
  } else {
    solver_->clear_moving_obstacle();
  }
  // The previous plan started one tick ago: drop its first control.
  if (!plan_.empty()) shift_plan(plan_, horizon);
  const bool end = horizon <= settings_.end_ticks;
  solver_->set_max_iterations(end ? settings_.end_iterations : settings_.ilqr.max_iterations);
  const int every = end ? settings_.end_restart_every : settings_.restart_every;
  const bool restart = every > 0 && tick % every == 0;
  MultiStartSettings multistart = settings_.multistart;
  if (end) multistart.detours = settings_.end_detours;
  const IlqrResult& r = restart ? solver_->solve_multistart(x, goal, horizon, plan_, multistart)
                                : solver_->solve(x, goal, horizon, plan_);
  debug.solver_iterations = r.iterations;
  debug.solver_converged = r.converged;
  debug.solver_failed = r.failed;
  debug.plan_cost = r.cost;
  if (r.failed) {
    // Keep the previous plan (already shifted); with none, brake.
    ++failures_;
    if (plan_.empty()) brake_plan(x, horizon);
  } else {
    plan_.assign(solver_->controls().begin(), solver_->controls().end());
    debug.ee_path.assign(solver_->end_effector_path().begin(), solver_->end_effector_path().end());
  }
  debug.goal = goal;
  return plan_.front();
}

}  // namespace bc
