// The line search stops rolling out a step once the cost summed so far rules it out (possible when
// every term is nonnegative, CostTerm::nonnegative). That must change nothing but the work: the same
// solve with a cost that does not claim nonnegativity rolls every step out to the end, and is the
// reference here.
#include <gtest/gtest.h>

#include <vector>

#include "planning/control/arm_cost.hpp"
#include "planning/control/ilqr.hpp"
#include "planning/control/reach_guess.hpp"
#include "planning/model/holonomic_arm.hpp"

namespace bc {
namespace {

// A node term of value 0 that counts its evaluations; `claims` is what it says of its sign. Adding
// 0.0 leaves every partial sum's bits as they were.
class CountingZero final : public CostTerm<HolonomicArm> {
 public:
  explicit CountingZero(bool claims) : claims_(claims) {}
  double value(int, const State&, const Control*) const override {
    ++calls;
    return 0.0;
  }
  void add_derivatives(int, const State&, const Control*, Expansion<HolonomicArm>&) const override {}
  bool nonnegative() const override { return claims_; }
  mutable long calls = 0;

 private:
  bool claims_;
};

struct SolveRun {
  std::vector<Vec4> controls;
  std::vector<double> history;
  long evaluations = 0;
};

// The planners' kind of solve: obstacles between the robot and the goal, the balloon's path to keep
// clear of, a multi-start (its cold guesses take short steps) and warm-started ticks after it.
SolveRun solve(bool claims_nonnegative) {
  const RobotParams params;
  const HolonomicArm robot(params, 0.1);
  std::vector<Rect> obstacles;
  for (const Vec2& c : {Vec2(2.0, 2.0), Vec2(4.0, 2.0), Vec2(2.0, 4.0), Vec2(4.0, 4.0)}) {
    obstacles.push_back(Rect{c, Vec2(0.6, 0.6)});
  }
  ArmCostSettings cs;
  cs.w_reach = 10.0;
  ArmCost<HolonomicArm> cost(robot, cs, obstacles, Vec2(6.0, 6.0), 80);
  std::vector<Vec2> path;
  for (int t = 0; t <= 80; ++t) path.push_back(Vec2(5.0 - 0.04 * t, 4.8 - 0.03 * t));
  cost.moving_disc().set(path, 0.475, 5000.0, 0.195);
  CountingZero counter(claims_nonnegative);
  Cost<HolonomicArm> c = cost.cost();
  c.nodes.push_back(&counter);
  const Problem<HolonomicArm> problem{robot, c, -robot.control_limit(), robot.control_limit()};
  IlqrSettings settings;
  settings.max_iterations = 5;
  Ilqr<HolonomicArm> solver(problem, settings, 80);

  SolveRun run;
  Vec8 x = robot_start_state(params);
  const Vec2 goal(4.6, 3.1);
  cost.goal().set_goal(goal);
  MultiStartSettings m;
  m.candidate_iterations = 5;
  std::vector<Vec4> plan;
  plan.reserve(80);
  for (int tick = 0; tick < 6; ++tick) {
    const int horizon = 80 - tick;
    const IlqrResult& r =
        tick == 0 ? solver.solve_multistart(x, horizon, plan, multistart_candidates(m), m.candidate_iterations,
                                            [&](int i, std::vector<Vec4>& out) {
                                              reach_guess(robot, x, goal, horizon, multistart_offset(m, i), out);
                                            })
                  : solver.solve(x, horizon, plan);
    EXPECT_FALSE(r.failed);
    plan = solver.controls();
    run.controls.insert(run.controls.end(), plan.begin(), plan.end());
    run.history.insert(run.history.end(), solver.cost_history().begin(), solver.cost_history().end());
    x = robot.step(x, plan.front());
    shift_plan(plan, horizon - 1);
  }
  run.evaluations = counter.calls;
  return run;
}

TEST(IlqrEarlyExit, SameBitsAsFullRolloutsWithFewerNodeEvaluations) {
  const SolveRun early = solve(true);
  const SolveRun full = solve(false);
  ASSERT_EQ(early.controls.size(), full.controls.size());
  ASSERT_EQ(early.history.size(), full.history.size());
  for (std::size_t i = 0; i < full.controls.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      // Bitwise: == on doubles, not a tolerance.
      ASSERT_EQ(early.controls[i][k], full.controls[i][k]) << "control " << i << " axis " << k;
    }
  }
  for (std::size_t i = 0; i < full.history.size(); ++i) ASSERT_EQ(early.history[i], full.history[i]) << i;
  // Rejected steps were cut short: fewer node evaluations than the full rollouts made.
  EXPECT_LT(early.evaluations, full.evaluations);
}

}  // namespace
}  // namespace bc
