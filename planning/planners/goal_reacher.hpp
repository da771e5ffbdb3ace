#pragma once
// The part every planner shares: given a goal for the end effector at the final tick T, plan the
// robot's accelerations with control-limited iLQR over the ticks left (a shrinking horizon), warm-
// started from the previous tick's plan shifted by one tick, with a multi-start from sideways
// detours every few ticks (the escape from the obstacle hinge's local minimum). A failed solve keeps
// the previous plan, shifted.
#include <memory>
#include <vector>

#include "planning/control/ilqr.hpp"
#include "planning/planners/planner.hpp"

namespace bc {

struct GoalReacherSettings {
  IlqrSettings ilqr = default_ilqr_settings();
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
  // The base keeps clear of the balloon's predicted path (IlqrSolver::set_moving_obstacle): the
  // balloon it bumps is knocked off the path its goal was predicted on.
  double balloon_weight = 5000.0;    // weight of the squared hinge, 1/m^2; 0 disables
  double balloon_clearance = 0.1;    // m, beyond base radius + balloon radius
  // The links too keep clear of it (but for the open gripper): a link that sweeps the balloon knocks
  // it away as surely as the base does.
  double arm_clearance = 0.05;       // m, beyond balloon radius + half the link's width (0.02 m); < 0 disables

  // The solver's defaults with the wall-clock cap off (a cap that binds makes the result depend on
  // the machine's speed, and the project promises the same bits for the same seed), 5 iterations a
  // tick instead of 50, and the arm's extension at T held to 0.6 m (RobotCostSettings::w_reach):
  // the base then ends near the balloon, where the observations are sharp (docs/method.md).
  static IlqrSettings default_ilqr_settings();
  static MultiStartSettings default_multistart();
};

class GoalReacher {
 public:
  explicit GoalReacher(const GoalReacherSettings& settings = GoalReacherSettings{});

  void reset(const PlannerContext& context);
  // u(t) that brings FK_E(x(T)) to `goal`; fills the plan fields of `debug`. `balloon_path`, when
  // given, holds the balloon's predicted positions at ticks t, t+1, ..., T for the base to avoid.
  Vec4 act(int tick, const Vec8& x, const Vec2& goal, PlanDebug& debug,
           const std::vector<Vec2>* balloon_path = nullptr);

  int failures() const { return failures_; }

 private:
  // The controls that stop the robot from x as fast as the limits allow, into plan_.
  void brake_plan(const Vec8& x, int horizon);

  GoalReacherSettings settings_;
  int ticks_ = 0;
  double dt_ = 0.1;              // s per tick
  RobotParams robot_;
  double balloon_margin_ = 0.0;  // base radius + balloon radius + clearance, m
  double arm_margin_ = 0.0;      // balloon radius + link half-width + arm clearance, m; 0: off
  std::unique_ptr<IlqrSolver> solver_;
  std::vector<Vec4> plan_;  // the last accepted controls, from the tick they were planned at
  int failures_ = 0;
};

}  // namespace bc
