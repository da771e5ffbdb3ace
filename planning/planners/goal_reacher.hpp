#pragma once
// The part every planner shares: given a goal for the end effector at the final tick T, plan the
// robot's controls with control-limited iLQR over the ticks left (a shrinking horizon), warm-started
// from the previous tick's plan shifted by one tick, with a multi-start from the robot's reach
// guesses every few ticks (the escape from the obstacle hinge's local minimum). A failed solve keeps
// the previous plan, shifted. For any arm robot model (HolonomicArm, DifferentialArm).
#include <memory>
#include <vector>

#include "planning/control/arm_cost.hpp"
#include "planning/control/ilqr.hpp"
#include "planning/control/reach_guess.hpp"
#include "planning/planners/planner.hpp"

namespace bc {

struct GoalReacherSettings {
  IlqrSettings ilqr = default_ilqr_settings();
  ArmCostSettings cost = default_cost_settings();
  // Tried on restart ticks: the given plan, the straight reach guess and 2 detours, 5 iterations
  // each, then the cheapest solved on (MultiStartSettings).
  MultiStartSettings multistart = default_multistart();
  int restart_every = 5;          // ticks between multi-start solves (tick 0 is one)
  // With end_ticks or fewer ticks left, up to end_iterations iterations a solve instead of
  // ilqr.max_iterations, and a multi-start solve every end_restart_every ticks: the last goals move
  // most (the prediction sharpens as the robot closes in), a plan warm-started from the last one
  // can stay in a local minimum the reach guess escapes, and at 20 nodes or fewer a solve is cheap.
  // The detours are for obstacles on the way to a far goal; near the end only the straight reach
  // guess is tried (end_detours), which keeps the multi-start every tick cheap.
  int end_ticks = 20;
  int end_iterations = 30;
  int end_restart_every = 1;
  int end_detours = 0;
  // The base keeps clear of the balloon's predicted path (MovingDisc): the balloon it bumps is
  // knocked off the path its goal was predicted on.
  double balloon_weight = 5000.0;    // weight of the squared hinge, 1/m^2; 0 disables
  double balloon_clearance = 0.1;    // m, beyond base radius + balloon radius
  // The links too keep clear of it (but for the open gripper): a link that sweeps the balloon knocks
  // it away as surely as the base does.
  double arm_clearance = 0.05;       // m, beyond balloon radius + half the link's width (0.02 m); < 0 disables

  // The solver's defaults with the wall-clock cap off (a cap that binds makes the result depend on
  // the machine's speed, and the project promises the same bits for the same seed) and 5 iterations
  // a tick instead of 50.
  static IlqrSettings default_ilqr_settings();
  // The cost's defaults with the arm's extension at T held to 0.6 m (ArmCostSettings::w_reach): the
  // base then ends near the balloon, where the observations are sharp (docs/method.md).
  static ArmCostSettings default_cost_settings();
  static MultiStartSettings default_multistart();
};

template <class Robot>
class GoalReacher {
 public:
  using State = typename Robot::State;
  using Control = typename Robot::Control;

  explicit GoalReacher(const GoalReacherSettings& settings = GoalReacherSettings{});
  GoalReacher(const GoalReacher&) = delete;
  GoalReacher& operator=(const GoalReacher&) = delete;

  void reset(const PlannerContext& context);
  // u(t) that brings FK_E(x(T)) to `goal`; fills the plan fields of `belief`. `balloon_path`, when
  // given, holds the balloon's predicted positions at ticks t, t+1, ..., T for the robot to avoid.
  Control act(int tick, const State& x, const Vec2& goal, Belief& belief,
              const std::vector<Vec2>* balloon_path = nullptr);

  const Robot& robot() const { return robot_; }
  const GoalReacherSettings& settings() const { return settings_; }
  // The state the last act() plans to reach at T (its plan's last state; the state it was given
  // when the solve failed, whose kept plan it does not roll out).
  const State& planned_final_state() const { return final_state_; }
  int failures() const { return failures_; }

 private:
  GoalReacherSettings settings_;
  int ticks_ = 0;
  Robot robot_;
  double balloon_margin_ = 0.0;  // base radius + balloon radius + clearance, m
  double arm_margin_ = 0.0;      // balloon radius + link half-width + arm clearance, m; 0: off
  // The cost points at robot_, the problem at the cost, the solver at the problem.
  std::unique_ptr<ArmCost<Robot>> cost_;
  std::unique_ptr<Problem<Robot>> problem_;
  std::unique_ptr<Ilqr<Robot>> solver_;
  std::vector<Control> plan_;  // the last accepted controls, from the tick they were planned at
  State final_state_ = State::Zero();
  int failures_ = 0;
};

extern template class GoalReacher<HolonomicArm>;
extern template class GoalReacher<DifferentialArm>;

}  // namespace bc
