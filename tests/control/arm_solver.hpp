#pragma once
// The paper robot's solve as the control tests pose it: the HolonomicArm model, its ArmCost, the
// problem over them and the iLQR solver, with the goal set before each solve and the multi-start's
// guesses made as the planners make them (GoalReacher: reach_guess at multistart_offset). Neither
// copied nor moved: the cost points at the robot, the solver at the problem.
#include <vector>

#include "planning/control/arm_cost.hpp"
#include "planning/control/ilqr.hpp"
#include "planning/control/reach_guess.hpp"
#include "planning/model/holonomic_arm.hpp"

namespace bc::test {

class ArmSolver {
 public:
  using Robot = HolonomicArm;

  ArmSolver(const RobotParams& params, const std::vector<Rect>& obstacles, const Vec2& world_size,
            const IlqrSettings& settings = IlqrSettings{}, int max_horizon = 80,
            const ArmCostSettings& cost = ArmCostSettings{}, double dt = 0.1)
      : robot_(params, dt),
        cost_(robot_, cost, obstacles, world_size, max_horizon),
        problem_{robot_, cost_.cost(), -robot_.control_limit(), robot_.control_limit()},
        solver_(problem_, settings, max_horizon) {}
  ArmSolver(const ArmSolver&) = delete;
  ArmSolver& operator=(const ArmSolver&) = delete;

  // Plans `horizon` ticks from x0 for the end effector to be at `goal` at the last one.
  const IlqrResult& solve(const Vec8& x0, const Vec2& goal, int horizon, const std::vector<Vec4>& initial) {
    cost_.goal().set_goal(goal);
    return solver_.solve(x0, horizon, initial);
  }

  // As solve, with the given guess, then the straight reach guess and the detours of `multistart`.
  const IlqrResult& solve_multistart(const Vec8& x0, const Vec2& goal, int horizon, const std::vector<Vec4>& initial,
                                     const MultiStartSettings& multistart = MultiStartSettings{}) {
    cost_.goal().set_goal(goal);
    return solver_.solve_multistart(x0, horizon, initial, multistart_candidates(multistart),
                                    multistart.candidate_iterations, [&](int i, std::vector<Vec4>& out) {
                                      reach_guess(robot_, x0, goal, horizon, multistart_offset(multistart, i), out);
                                    });
  }

  // A disc the robot keeps clear of: path[t] is its centre at node t of the next solves.
  void set_moving_obstacle(const std::vector<Vec2>& path, double margin, double weight, double arm_margin = 0.0) {
    cost_.moving_disc().set(path, margin, weight, arm_margin);
  }

  // FK_E of the planned states 1..N.
  std::vector<Vec2> end_effector_path() const {
    std::vector<Vec2> out;
    for (std::size_t t = 1; t < states().size(); ++t) out.push_back(robot_.end_effector(states()[t]));
    return out;
  }

  const IlqrResult& result() const { return solver_.result(); }
  const std::vector<Vec4>& controls() const { return solver_.controls(); }
  const std::vector<Vec8>& states() const { return solver_.states(); }
  const std::vector<Ilqr<Robot>::Gain>& gains() const { return solver_.gains(); }
  const std::vector<double>& cost_history() const { return solver_.cost_history(); }
  const IlqrSettings& settings() const { return solver_.settings(); }
  void set_max_iterations(int n) { solver_.set_max_iterations(n); }

  const Robot& robot() const { return robot_; }
  const ArmCost<Robot>& cost() const { return cost_; }
  const Problem<Robot>& problem() const { return problem_; }

 private:
  Robot robot_;
  ArmCost<Robot> cost_;
  Problem<Robot> problem_;
  Ilqr<Robot> solver_;
};

}  // namespace bc::test
