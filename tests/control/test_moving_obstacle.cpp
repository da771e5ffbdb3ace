// The moving disc the base keeps clear of (the balloon's predicted path): the penalty's derivatives
// against finite differences, and a plan that would run the base through the disc and no longer does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "control/arm_solver.hpp"
#include "planning/control/arm_cost.hpp"
#include "planning/model/holonomic_arm.hpp"

namespace bc {
namespace {

TEST(DiscPenalty, ValueByHandAndZeroOutsideTheMargin) {
  // |p - c| = 0.3, margin 0.5: 10 * 0.2^2 = 0.4.
  EXPECT_NEAR(disc_penalty(Vec2(1.3, 1.0), Vec2(1.0, 1.0), 0.5, 10.0).value, 0.4, 1e-14);
  const BasePenalty outside = disc_penalty(Vec2(2.0, 1.0), Vec2(1.0, 1.0), 0.5, 10.0);
  EXPECT_EQ(outside.value, 0.0);
  EXPECT_EQ(outside.grad.norm(), 0.0);
}

TEST(DiscPenalty, GradientMatchesFiniteDifferencesAndHessianIsGaussNewton) {
  const Vec2 c(1.0, 2.0);
  for (const Vec2& p : {Vec2(1.2, 2.1), Vec2(0.9, 1.7), Vec2(1.05, 2.3)}) {
    const BasePenalty b = disc_penalty(p, c, 0.5, 7.0);
    const double h = 1e-6;
    for (int i = 0; i < 2; ++i) {
      Vec2 pp = p, pm = p;
      pp[i] += h;
      pm[i] -= h;
      const double fd = (disc_penalty(pp, c, 0.5, 7.0).value - disc_penalty(pm, c, 0.5, 7.0).value) / (2 * h);
      EXPECT_NEAR(b.grad[i], fd, 1e-6);
    }
    // Gauss-Newton: 2 w n n^T, with n the unit direction from c to p.
    const Vec2 n = (p - c).normalized();
    EXPECT_LT((b.hess - 14.0 * n * n.transpose()).norm(), 1e-12);
  }
}

TEST(Ilqr, BaseKeepsClearOfAMovingDiscOnItsWay) {
  // The base goes from (1, 1) to put the end effector at (4, 1); a disc sits on the straight line
  // at (2.5, 1) all along. Without the penalty the base passes through it; with it, it keeps its
  // margin.
  RobotParams robot;
  robot.base = Vec2(1.0, 1.0);
  robot.joints = Vec2(0.0, 0.0);  // arm stretched along +x: the end effector 1 m ahead of the base
  IlqrSettings settings;
  settings.max_solve_time = 0.0;
  test::ArmSolver solver(robot, {}, Vec2(6.0, 3.0), settings, 40);
  const Vec8 x0 = robot_start_state(robot);
  const Vec2 goal(4.0, 1.0);
  const auto min_distance = [&](const Vec2& c) {
    double d = std::numeric_limits<double>::infinity();
    for (const Vec8& x : solver.states()) d = std::min(d, (x.head<2>() - c).norm());
    return d;
  };
  const Vec2 disc(2.5, 1.0);
  solver.solve(x0, goal, 40, {});
  EXPECT_LT(min_distance(disc), 0.1);

  const std::vector<Vec2> path(41, disc);
  solver.set_moving_obstacle(path, 0.5, 5000.0);
  const IlqrResult& r = solver.solve_multistart(x0, goal, 40, {});
  ASSERT_FALSE(r.failed);
  EXPECT_GT(min_distance(disc), 0.45);
  EXPECT_LT((solver.end_effector_path().back() - goal).norm(), 0.02);
}

}  // namespace
}  // namespace bc

namespace bc {
namespace {

TEST(ArmDiscPenalty, GradientMatchesFiniteDifferencesAndGripperIsFree) {
  const RobotParams params;  // links 0.5, 0.5; gripper 0.2
  const HolonomicArm robot(params, 0.1);
  Vec8 x = Vec8::Zero();
  x.head<2>() = Vec2(1.0, 1.0);
  x[rx::kTheta1] = 0.3;
  x[rx::kTheta2] = -0.5;
  const Vec2 elbow = elbow_position(params, x);
  // A point 0.05 m off link 1's middle, and one 0.05 m off link 2's colliding part.
  const Vec2 n1(-std::sin(0.3), std::cos(0.3));
  for (const Vec2& c : {Vec2(0.5 * (x.head<2>() + elbow) + 0.05 * n1), Vec2(elbow + 0.2 * Vec2(std::cos(-0.2), std::sin(-0.2)) + Vec2(0.0, 0.05))}) {
    const ArmPenalty<4> a = arm_disc_penalty(robot, x, c, 0.175, 100.0);
    ASSERT_GT(a.value, 0.0);
    const double h = 1e-6;
    for (int i = 0; i < 4; ++i) {
      Vec8 xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const double fd = (arm_disc_penalty(robot, xp, c, 0.175, 100.0).value -
                         arm_disc_penalty(robot, xm, c, 0.175, 100.0).value) / (2 * h);
      EXPECT_NEAR(a.grad[i], fd, 1e-5) << "coordinate " << i;
    }
  }
  // The balloon in the open gripper, at the end effector itself: no penalty (the colliding part of
  // link 2 ends 0.2 m before the tip, beyond the 0.175 m margin).
  EXPECT_EQ(arm_disc_penalty(robot, x, end_effector(params, x), 0.175, 100.0).value, 0.0);
}

}  // namespace
}  // namespace bc
