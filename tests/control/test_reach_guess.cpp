// The differential robot's reach guess (reach_guess.hpp), rolled out through the model's own step:
// it turns in place, then drives forward onto the goal, never backs the base up (a guess that
// reverses first drives a base that starts in a corner into the wall behind it), and unfolds the arm
// to the extension it is given.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "planning/control/reach_guess.hpp"
#include "planning/model/differential_arm.hpp"

namespace bc {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The states x[0] = x0, ..., x[t + 1] after the control of tick t.
std::vector<DifferentialArm::State> roll_out(const DifferentialArm& robot, const DifferentialArm::State& x0,
                                             const std::vector<Vec4>& u) {
  std::vector<DifferentialArm::State> x{x0};
  for (const Vec4& ut : u) x.push_back(robot.step(x.back(), ut));
  return x;
}

DifferentialArm make_robot() {
  RobotParams p;
  p.drive = Drive::kDifferential;
  p.base = Vec2(0.5, 0.5);  // the shipped scenes' start corner, facing +x
  p.heading = 0.0;
  p.max_turn_accel = 6.0;
  return DifferentialArm(p, 0.1);
}

// The ticks of the turn for a turn of `angle` rad: the rest-to-rest minimum-energy turn whose peak
// acceleration 6 angle / tau^2 is half the limit, tau = sqrt(12 angle / limit), in whole ticks.
int turn_ticks(double angle, double limit, double dt) { return static_cast<int>(std::ceil(std::sqrt(12.0 * angle / limit) / dt)); }

TEST(ReachGuess, DifferentialBaseTurnsInPlaceThenDrivesForwardOntoTheGoal) {
  const DifferentialArm robot = make_robot();
  const DifferentialArm::State x0 = robot.start_state();
  const Vec2 goal(3.5, 2.0);  // ahead and to the left, beyond the arm's reach
  constexpr int N = 60;
  std::vector<Vec4> u;
  reach_guess(robot, x0, goal, N, 0.0, u);
  ASSERT_EQ(static_cast<int>(u.size()), N);
  const std::vector<DifferentialArm::State> r = roll_out(robot, x0, u);

  // Where the turn ends: the first tick at which the base no longer turns.
  int k = 1;
  while (k < N && std::abs(r[static_cast<std::size_t>(k)][dx::kTurnRate]) > 1e-9) ++k;
  const double turn = r[static_cast<std::size_t>(k)][dx::kHeading] - x0[dx::kHeading];
  ASSERT_GT(turn, 0.1);  // a left turn of some size, the short way
  ASSERT_LT(turn, kPi / 2);
  // Its length is the closed form's for this angle, well short of half the horizon: the base sets
  // off early. Until then the base stands where it started (from rest, no forward command at all).
  EXPECT_EQ(k, turn_ticks(turn, 6.0, 0.1));
  EXPECT_LT(k, N / 2);
  for (int t = 0; t <= k; ++t) {
    EXPECT_EQ(r[static_cast<std::size_t>(t)].head<2>(), x0.head<2>()) << "tick " << t;
  }
  // Then forward only, and to rest on the goal, within the limits.
  for (int t = 0; t <= N; ++t) EXPECT_GE(r[static_cast<std::size_t>(t)][dx::kSpeed], -1e-12) << "tick " << t;
  for (const Vec4& ut : u) EXPECT_TRUE((ut.cwiseAbs().array() <= robot.control_limit().array()).all());
  const DifferentialArm::State& xN = r.back();
  EXPECT_LT(std::abs(xN[dx::kSpeed]) + std::abs(xN[dx::kTurnRate]), 1e-9);
  EXPECT_LT((robot.end_effector(xN) - goal).norm(), 1e-3) << robot.end_effector(xN).transpose();
}

TEST(ReachGuess, DifferentialBaseMovingTowardsAWallBrakesWithoutBackingUp) {
  const DifferentialArm robot = make_robot();
  DifferentialArm::State x0 = robot.start_state();
  x0[dx::kHeading] = kPi;  // facing the wall at x = 0, 0.5 m away
  constexpr double v0 = 0.2;  // and moving towards it, m/s
  x0[dx::kSpeed] = v0;
  const Vec2 goal(3.0, 1.0);  // behind it: a half turn first
  constexpr int N = 70;
  for (const double offset : {0.0, 0.8, -0.8}) {
    std::vector<Vec4> u;
    reach_guess(robot, x0, goal, N, offset, u);
    const std::vector<DifferentialArm::State> r = roll_out(robot, x0, u);
    double least_x = x0[dx::kBaseX];
    for (const auto& x : r) {
      EXPECT_GE(x[dx::kSpeed], -1e-12) << "offset " << offset;
      least_x = std::min(least_x, x[dx::kBaseX]);
    }
    // Braking evenly from v0 over a turn of tau seconds covers v0 tau / 2, and no turn exceeds a full
    // one, tau = sqrt(12 * 2 pi / 6) = 3.5 s: at most 0.35 m, so the base stays 0.15 m from the wall.
    const double braking_travel = v0 * std::sqrt(12.0 * 2.0 * kPi / 6.0) / 2.0;
    EXPECT_GT(least_x, 0.5 - braking_travel) << "offset " << offset;
    // The heading is chosen from where the base started, so the end effector misses the goal by at
    // most that travel (its part across the new heading), which the solve then corrects.
    EXPECT_LT((robot.end_effector(r.back()) - goal).norm(), braking_travel) << "offset " << offset;
  }
}

TEST(ReachGuess, DifferentialArmUnfoldsToTheGivenExtensionStraightAheadOfTheBase) {
  const DifferentialArm robot = make_robot();
  const DifferentialArm::State x0 = robot.start_state();  // the arm folded: theta2 = 2.8
  const Vec2 goal(3.5, 2.0);
  constexpr int N = 60;
  constexpr double kExtension = 0.6;
  std::vector<Vec4> u;
  reach_guess(robot, x0, goal, N, 0.0, u, kExtension);
  const std::vector<DifferentialArm::State> r = roll_out(robot, x0, u);
  const DifferentialArm::State& xN = r.back();
  // The law of cosines for the elbow: |FK_E - p_R|^2 = l1^2 + l2^2 + 2 l1 l2 cos theta2.
  const Vec2 arm = robot.end_effector(xN) - robot.base(xN);
  EXPECT_NEAR(arm.norm(), kExtension, 1e-9);
  EXPECT_NEAR(std::cos(xN[dx::kTheta2]), (kExtension * kExtension - 0.5) / 0.5, 1e-9);
  EXPECT_GT(xN[dx::kTheta2], 0.0);  // the elbow stays on the side it started on
  // Straight ahead: no part of the arm's reach across the heading.
  const double psi = xN[dx::kHeading];
  EXPECT_NEAR(-std::sin(psi) * arm.x() + std::cos(psi) * arm.y(), 0.0, 1e-9);
  EXPECT_GT(std::cos(psi) * arm.x() + std::sin(psi) * arm.y(), 0.0);
  // And the end effector on the goal, everything at rest.
  EXPECT_LT((robot.end_effector(xN) - goal).norm(), 1e-3);
  EXPECT_LT(xN.tail<4>().norm(), 1e-9);
}

}  // namespace
}  // namespace bc
