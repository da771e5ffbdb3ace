// The planning cost: hand-worked values, and every analytic derivative against central finite
// differences.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "planning/control/robot_cost.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

std::vector<Rect> paper_obstacles() {
  std::vector<Rect> obs;
  for (const Vec2& c : {Vec2(2.0, 2.0), Vec2(4.0, 2.0), Vec2(2.0, 4.0), Vec2(4.0, 4.0)}) obs.push_back(Rect{c, Vec2(0.4, 0.4)});
  return obs;
}

RobotCost make_cost(ObstacleDistance metric, const std::vector<Rect>& obstacles) {
  RobotCostSettings s;
  s.obstacle_distance = metric;
  return RobotCost(RobotParams{}, s, obstacles, Vec2(6.0, 6.0));
}

// Central differences of the value (gradient) and of the analytic gradient (Hessian).
Vec2 fd_gradient(const RobotCost& c, const Vec2& p, double h) {
  Vec2 g;
  for (int i = 0; i < 2; ++i) {
    Vec2 a = p, b = p;
    a[i] += h;
    b[i] -= h;
    g[i] = (c.base_penalty(a) - c.base_penalty(b)) / (2.0 * h);
  }
  return g;
}

Mat2 fd_hessian(const RobotCost& c, const Vec2& p, double h) {
  Mat2 H;
  for (int i = 0; i < 2; ++i) {
    Vec2 a = p, b = p;
    a[i] += h;
    b[i] -= h;
    H.col(i) = (c.base_penalty_derivatives(a, HessianKind::kExact).grad -
                c.base_penalty_derivatives(b, HessianKind::kExact).grad) / (2.0 * h);
  }
  return H;
}

TEST(RobotCost, HingeValuesByHand) {
  // A 0.4 x 1.6 wall at (2, 3); base radius 0.25, clearance 0.05: margin 0.3 from the rectangle.
  const std::vector<Rect> wall{Rect{Vec2(2.0, 3.0), Vec2(0.4, 1.6)}};
  const RobotCost rect = make_cost(ObstacleDistance::kRectangle, wall);
  EXPECT_DOUBLE_EQ(rect.obstacle_margin(0), 0.3);
  EXPECT_EQ(rect.base_penalty(Vec2(1.45, 3.0)), 0.0);              // 0.35 from the face
  EXPECT_NEAR(rect.base_penalty(Vec2(1.6, 3.3)), 5000.0 * 0.01, 1e-9);  // 0.2 from the face
  // Beyond the corner (2.2, 3.8) by (0.1, 0.1): distance sqrt(0.02).
  const double gap = 0.3 - std::sqrt(0.02);
  EXPECT_NEAR(rect.base_penalty(Vec2(2.3, 3.9)), 5000.0 * gap * gap, 1e-9);
  // Inside, 0.1 deep behind the left face: signed distance -0.1, gap 0.4.
  EXPECT_NEAR(rect.base_penalty(Vec2(1.9, 3.0)), 5000.0 * 0.16, 1e-9);

  // The prototype's metric: distance to the centre below radius + half diagonal + clearance.
  const RobotCost centre = make_cost(ObstacleDistance::kCenter, wall);
  const double margin = 0.25 + 0.05 + 0.5 * std::sqrt(0.4 * 0.4 + 1.6 * 1.6);
  EXPECT_NEAR(centre.obstacle_margin(0), margin, 1e-15);
  EXPECT_NEAR(centre.base_penalty(Vec2(2.0, 3.0 - 0.6)), 5000.0 * (margin - 0.6) * (margin - 0.6), 1e-9);

  // Walls: the base centre is kept in [0.3, 5.7] per axis.
  const RobotCost open = make_cost(ObstacleDistance::kRectangle, {});
  EXPECT_NEAR(open.base_penalty(Vec2(0.3, 5.7)), 0.0, 1e-20);
  EXPECT_NEAR(open.base_penalty(Vec2(0.2, 5.9)), 5000.0 * (0.01 + 0.04), 1e-9);
  EXPECT_NEAR(open.running(Vec8::Zero(), Vec4(1, 2, 3, 4)), 1e-3 * 30.0 + 5000.0 * 2 * 0.09, 1e-9);
}

TEST(RobotCost, BasePenaltyDerivativesMatchFiniteDifferences) {
  std::vector<Rect> obs = paper_obstacles();
  obs.push_back(Rect{Vec2(3.0, 5.0), Vec2(1.2, 0.3)});  // a non-square one
  // Points in every region: beside a face, beyond a corner, inside, near two obstacles, at a wall,
  // all away from the kinks (the margin, the region boundaries).
  const Vec2 points[] = {Vec2(1.62, 2.05), Vec2(2.31, 2.27), Vec2(1.93, 1.9),  Vec2(3.0, 2.1),
                         Vec2(2.9, 4.72),  Vec2(3.75, 5.2),  Vec2(0.21, 4.1),  Vec2(4.25, 1.55),
                         Vec2(5.8, 0.25),  Vec2(2.43, 3.61)};
  for (const ObstacleDistance metric : {ObstacleDistance::kRectangle, ObstacleDistance::kCenter}) {
    const RobotCost c = make_cost(metric, obs);
    int active = 0;
    for (const Vec2& p : points) {
      const BasePenalty b = c.base_penalty_derivatives(p, HessianKind::kExact);
      EXPECT_NEAR(b.value, c.base_penalty(p), 1e-12 * (1.0 + b.value));
      if (b.value > 0.0) ++active;
      const double scale = 1.0 + b.grad.norm();
      EXPECT_LT((b.grad - fd_gradient(c, p, 1e-6)).norm(), 1e-6 * scale) << p.transpose();
      const double hscale = 1.0 + b.hess.norm();
      EXPECT_LT((b.hess - fd_hessian(c, p, 1e-6)).norm(), 1e-5 * hscale) << p.transpose();
      // Gauss-Newton drops the curvature of the distance: positive semi-definite.
      const Mat2 gn = c.base_penalty_derivatives(p, HessianKind::kGaussNewton).hess;
      // (A symmetric 2x2 matrix is PSD iff its trace and determinant are non-negative.)
      EXPECT_GE(gn.trace(), 0.0);
      EXPECT_GE(gn.determinant(), -1e-9 * (1.0 + gn.squaredNorm()));
    }
    EXPECT_GE(active, 8);  // the points do sit inside the hinges
  }
}

TEST(RobotCost, GaussNewtonEqualsExactBesideAFace) {
  // Where the distance is linear (beside a face) its curvature is zero: nothing to drop.
  const RobotCost c = make_cost(ObstacleDistance::kRectangle, paper_obstacles());
  const Vec2 p(1.62, 2.05);
  const Mat2 exact = c.base_penalty_derivatives(p, HessianKind::kExact).hess;
  const Mat2 gn = c.base_penalty_derivatives(p, HessianKind::kGaussNewton).hess;
  EXPECT_LT((exact - gn).norm(), 1e-12);
  EXPECT_NEAR(exact(0, 0), 2.0 * 5000.0, 1e-9);
}

Vec8 random_state(Rng& rng) {
  Vec8 x;
  x << rng.uniform(0.5, 5.5), rng.uniform(0.5, 5.5), rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-1, 1),
      rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1);
  return x;
}

TEST(RobotCost, TerminalDerivativesMatchFiniteDifferences) {
  RobotCostSettings s;
  s.terminal_state_weight.diagonal() << 0, 0, 0, 0, 0.5, 0.7, 0.2, 0.3;  // a terminal velocity cost
  s.terminal_state_weight(4, 6) = 0.1;                                   // and an asymmetric entry
  s.terminal_state_target << 0, 0, 0, 0, 0.1, -0.2, 0.3, 0.0;
  const RobotCost c(RobotParams{}, s, paper_obstacles(), Vec2(6.0, 6.0));
  Rng rng(99);
  const Vec2 goal(3.1, 2.9);
  for (int trial = 0; trial < 30; ++trial) {
    Vec8 x = random_state(rng);
    if (trial == 0) x.head<2>() = Vec2(1.62, 2.05);  // inside a hinge too
    Vec8 lx;
    Mat8 lxx;
    c.terminal_derivatives(x, goal, HessianKind::kExact, lx, lxx);
    const double h = 1e-6;
    Vec8 fd_g;
    Mat8 fd_h;
    for (int i = 0; i < 8; ++i) {
      Vec8 a = x, b = x;
      a[i] += h;
      b[i] -= h;
      fd_g[i] = (c.terminal(a, goal) - c.terminal(b, goal)) / (2.0 * h);
      Vec8 ga, gb;
      Mat8 unused;
      c.terminal_derivatives(a, goal, HessianKind::kExact, ga, unused);
      c.terminal_derivatives(b, goal, HessianKind::kExact, gb, unused);
      fd_h.col(i) = (ga - gb) / (2.0 * h);
    }
    EXPECT_LT((lx - fd_g).norm(), 1e-6 * (1.0 + lx.norm())) << "trial " << trial;
    EXPECT_LT((lxx - fd_h).norm(), 1e-5 * (1.0 + lxx.norm())) << "trial " << trial;
  }
}

TEST(RobotCost, ArmExtensionByHandAndItsDerivativeByFiniteDifferences) {
  const RobotParams robot;  // links 0.5 and 0.5
  EXPECT_NEAR(arm_extension(robot, 0.0).r, 1.0, 1e-15);                    // stretched
  EXPECT_NEAR(arm_extension(robot, M_PI / 2).r, std::sqrt(0.5), 1e-15);    // a right angle
  EXPECT_NEAR(arm_extension(robot, 2.0 * M_PI / 3).r, 0.5, 1e-15);         // an equilateral triangle
  EXPECT_NEAR(arm_extension(robot, M_PI).r, 0.0, 1e-7);                    // folded back
  for (double th : {0.3, 1.0, 1.9, 2.8, -1.2}) {
    const double h = 1e-6;
    const double fd = (arm_extension(robot, th + h).r - arm_extension(robot, th - h).r) / (2 * h);
    EXPECT_NEAR(arm_extension(robot, th).dr, fd, 1e-8) << "theta2 " << th;
  }
}

TEST(RobotCost, ReachHingeByHandZeroWithinReachAndGradientByFiniteDifferences) {
  RobotCostSettings s;
  s.w_terminal = 0.0;  // the reach term alone (the base in the open: no hinge)
  s.w_reach = 10.0;
  s.reach_max = 0.6;
  const RobotCost c(RobotParams{}, s, {}, Vec2(6.0, 6.0));
  const Vec2 goal(0.0, 0.0);
  Vec8 x = Vec8::Zero();
  x.head<2>() = Vec2(3.0, 3.0);
  // theta2 = pi/2: r = sqrt(0.5), h = r - 0.6; value w h^2; dr/dtheta2 = -l1 l2 / r; the Gauss-Newton
  // second derivative 2 w dr^2 = 2 * 10 * 0.0625 / 0.5 = 2.5.
  x[rx::kTheta2] = M_PI / 2;
  const double h = std::sqrt(0.5) - 0.6;
  EXPECT_NEAR(c.terminal(x, goal), 10.0 * h * h, 1e-14);
  Vec8 lx;
  Mat8 lxx;
  c.terminal_derivatives(x, goal, lx, lxx);
  EXPECT_NEAR(lx[rx::kTheta2], 2.0 * 10.0 * h * (-0.25 / std::sqrt(0.5)), 1e-14);
  EXPECT_NEAR(lxx(rx::kTheta2, rx::kTheta2), 2.5, 1e-12);
  EXPECT_NEAR(lx.norm(), std::abs(lx[rx::kTheta2]), 1e-15);  // theta2 is all it depends on
  // Within reach (r = 0.5 at 2 pi / 3): nothing.
  x[rx::kTheta2] = 2.0 * M_PI / 3;
  EXPECT_EQ(c.terminal(x, goal), 0.0);
  c.terminal_derivatives(x, goal, lx, lxx);
  EXPECT_EQ(lx.norm(), 0.0);
  EXPECT_EQ(lxx.norm(), 0.0);
  // The gradient against central differences, with the goal term on too.
  RobotCostSettings s2 = s;
  s2.w_terminal = 100.0;
  const RobotCost c2(RobotParams{}, s2, {}, Vec2(6.0, 6.0));
  const Vec2 goal2(3.4, 3.2);
  for (double th : {0.2, 0.9, 1.6, -0.7}) {
    x[rx::kTheta2] = th;
    c2.terminal_derivatives(x, goal2, lx, lxx);
    for (int i = 0; i < 4; ++i) {
      Vec8 a = x, b = x;
      a[i] += 1e-6;
      b[i] -= 1e-6;
      const double fd = (c2.terminal(a, goal2) - c2.terminal(b, goal2)) / 2e-6;
      EXPECT_NEAR(lx[i], fd, 1e-6 * (1.0 + std::abs(fd))) << "theta2 " << th << " coordinate " << i;
    }
  }
}

TEST(RobotCost, GaussNewtonTerminalHessianIsExactAtZeroResidual) {
  // The dropped term is 2 w_T sum_k r_k d2 FK_k: zero when the end effector is on the goal.
  const RobotCost c = make_cost(ObstacleDistance::kRectangle, {});
  Rng rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    Vec8 x = random_state(rng);
    x.head<2>() = Vec2(3.0, 3.0);  // clear of the walls
    const Vec2 goal = end_effector(RobotParams{}, x);
    Vec8 g1, g2;
    Mat8 exact, gn;
    c.terminal_derivatives(x, goal, HessianKind::kExact, g1, exact);
    c.terminal_derivatives(x, goal, HessianKind::kGaussNewton, g2, gn);
    EXPECT_LT(g1.norm(), 1e-12);
    EXPECT_LT((exact - gn).norm(), 1e-12 * (1.0 + exact.norm()));
    // And away from it they differ (so the option matters).
    c.terminal_derivatives(x, goal + Vec2(0.3, -0.2), HessianKind::kExact, g1, exact);
    c.terminal_derivatives(x, goal + Vec2(0.3, -0.2), HessianKind::kGaussNewton, g2, gn);
    EXPECT_GT((exact - gn).norm(), 1.0);
  }
}

}  // namespace
}  // namespace bc
