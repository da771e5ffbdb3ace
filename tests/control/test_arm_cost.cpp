// The planners' arm cost (ArmCost and its terms, on the paper's robot): hand-worked values, and every
// analytic derivative against central finite differences.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "planning/control/arm_cost.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

std::vector<Rect> paper_obstacles() {
  std::vector<Rect> obs;
  for (const Vec2& c : {Vec2(2.0, 2.0), Vec2(4.0, 2.0), Vec2(2.0, 4.0), Vec2(4.0, 4.0)}) obs.push_back(Rect{c, Vec2(0.4, 0.4)});
  return obs;
}

const Vec2 kWorld(6.0, 6.0);
constexpr int kHorizon = 80;  // N: the node the terminal terms are evaluated at

const HolonomicArm& paper_robot() {
  static const HolonomicArm robot(RobotParams{}, 0.1);
  return robot;
}

BaseHinges make_hinges(ObstacleDistance metric, const std::vector<Rect>& obstacles) {
  ArmCostSettings s;
  s.obstacle_distance = metric;
  return BaseHinges(RobotParams{}.base_radius, s, obstacles, kWorld);
}

// The whole cost with both Hessians (the goal's and the hinges') of the given kind.
ArmCost<HolonomicArm> make_cost(ArmCostSettings s, const std::vector<Rect>& obstacles,
                                HessianKind hessian = HessianKind::kGaussNewton) {
  s.terminal_hessian = hessian;
  s.base_hessian = hessian;
  return ArmCost<HolonomicArm>(paper_robot(), s, obstacles, kWorld, kHorizon);
}

// l_N(x): the sum of the cost's terminal terms' values.
double terminal(const Cost<HolonomicArm>& cost, const Vec8& x) { return cost.terminal_value(kHorizon, x); }

// Its gradient and Hessian: the sum of the terminal terms' derivatives.
void terminal_derivatives(const Cost<HolonomicArm>& cost, const Vec8& x, Vec8& lx, Mat8& lxx) {
  Expansion<HolonomicArm> q;
  q.set_zero();
  for (const CostTerm<HolonomicArm>* term : cost.terminal) term->add_derivatives(kHorizon, x, nullptr, q);
  lx = q.Qx;
  lxx = q.Qxx;
}

// Central differences of the value (gradient) and of the analytic gradient (Hessian).
Vec2 fd_gradient(const BaseHinges& c, const Vec2& p, double h) {
  Vec2 g;
  for (int i = 0; i < 2; ++i) {
    Vec2 a = p, b = p;
    a[i] += h;
    b[i] -= h;
    g[i] = (c.value(a) - c.value(b)) / (2.0 * h);
  }
  return g;
}

Mat2 fd_hessian(const BaseHinges& c, const Vec2& p, double h) {
  Mat2 H;
  for (int i = 0; i < 2; ++i) {
    Vec2 a = p, b = p;
    a[i] += h;
    b[i] -= h;
    H.col(i) = (c.derivatives(a, HessianKind::kExact).grad - c.derivatives(b, HessianKind::kExact).grad) / (2.0 * h);
  }
  return H;
}

TEST(ArmCost, HingeValuesByHand) {
  // A 0.4 x 1.6 wall at (2, 3); base radius 0.25, clearance 0.05: margin 0.3 from the rectangle.
  const std::vector<Rect> wall{Rect{Vec2(2.0, 3.0), Vec2(0.4, 1.6)}};
  const BaseHinges rect = make_hinges(ObstacleDistance::kRectangle, wall);
  EXPECT_DOUBLE_EQ(rect.obstacle_margin(0), 0.3);
  EXPECT_EQ(rect.value(Vec2(1.45, 3.0)), 0.0);              // 0.35 from the face
  EXPECT_NEAR(rect.value(Vec2(1.6, 3.3)), 5000.0 * 0.01, 1e-9);  // 0.2 from the face
  // Beyond the corner (2.2, 3.8) by (0.1, 0.1): distance sqrt(0.02).
  const double gap = 0.3 - std::sqrt(0.02);
  EXPECT_NEAR(rect.value(Vec2(2.3, 3.9)), 5000.0 * gap * gap, 1e-9);
  // Inside, 0.1 deep behind the left face: signed distance -0.1, gap 0.4.
  EXPECT_NEAR(rect.value(Vec2(1.9, 3.0)), 5000.0 * 0.16, 1e-9);

  // The prototype's metric: distance to the centre below radius + half diagonal + clearance.
  const BaseHinges centre = make_hinges(ObstacleDistance::kCenter, wall);
  const double margin = 0.25 + 0.05 + 0.5 * std::sqrt(0.4 * 0.4 + 1.6 * 1.6);
  EXPECT_NEAR(centre.obstacle_margin(0), margin, 1e-15);
  EXPECT_NEAR(centre.value(Vec2(2.0, 3.0 - 0.6)), 5000.0 * (margin - 0.6) * (margin - 0.6), 1e-9);

  // Walls: the base centre is kept in [0.3, 5.7] per axis.
  const BaseHinges open = make_hinges(ObstacleDistance::kRectangle, {});
  EXPECT_NEAR(open.value(Vec2(0.3, 5.7)), 0.0, 1e-20);
  EXPECT_NEAR(open.value(Vec2(0.2, 5.9)), 5000.0 * (0.01 + 0.04), 1e-9);
  // The running cost l(x, u) = lambda_u ||u||^2 + b(p_R(x)).
  const ArmCost<HolonomicArm> open_cost = make_cost(ArmCostSettings{}, {});
  EXPECT_NEAR(open_cost.cost().running_value(0, Vec8::Zero(), Vec4(1, 2, 3, 4)), 1e-3 * 30.0 + 5000.0 * 2 * 0.09, 1e-9);
}

TEST(ArmCost, BasePenaltyDerivativesMatchFiniteDifferences) {
  std::vector<Rect> obs = paper_obstacles();
  obs.push_back(Rect{Vec2(3.0, 5.0), Vec2(1.2, 0.3)});  // a non-square one
  // Points in every region: beside a face, beyond a corner, inside, near two obstacles, at a wall,
  // all away from the kinks (the margin, the region boundaries).
  const Vec2 points[] = {Vec2(1.62, 2.05), Vec2(2.31, 2.27), Vec2(1.93, 1.9),  Vec2(3.0, 2.1),
                         Vec2(2.9, 4.72),  Vec2(3.75, 5.2),  Vec2(0.21, 4.1),  Vec2(4.25, 1.55),
                         Vec2(5.8, 0.25),  Vec2(2.43, 3.61)};
  for (const ObstacleDistance metric : {ObstacleDistance::kRectangle, ObstacleDistance::kCenter}) {
    const BaseHinges c = make_hinges(metric, obs);
    int active = 0;
    for (const Vec2& p : points) {
      const BasePenalty b = c.derivatives(p, HessianKind::kExact);
      EXPECT_NEAR(b.value, c.value(p), 1e-12 * (1.0 + b.value));
      if (b.value > 0.0) ++active;
      const double scale = 1.0 + b.grad.norm();
      EXPECT_LT((b.grad - fd_gradient(c, p, 1e-6)).norm(), 1e-6 * scale) << p.transpose();
      const double hscale = 1.0 + b.hess.norm();
      EXPECT_LT((b.hess - fd_hessian(c, p, 1e-6)).norm(), 1e-5 * hscale) << p.transpose();
      // Gauss-Newton drops the curvature of the distance: positive semi-definite.
      const Mat2 gn = c.derivatives(p, HessianKind::kGaussNewton).hess;
      // (A symmetric 2x2 matrix is PSD iff its trace and determinant are non-negative.)
      EXPECT_GE(gn.trace(), 0.0);
      EXPECT_GE(gn.determinant(), -1e-9 * (1.0 + gn.squaredNorm()));
    }
    EXPECT_GE(active, 8);  // the points do sit inside the hinges
  }
}

TEST(ArmCost, GaussNewtonEqualsExactBesideAFace) {
  // Where the distance is linear (beside a face) its curvature is zero: nothing to drop.
  const BaseHinges c = make_hinges(ObstacleDistance::kRectangle, paper_obstacles());
  const Vec2 p(1.62, 2.05);
  const Mat2 exact = c.derivatives(p, HessianKind::kExact).hess;
  const Mat2 gn = c.derivatives(p, HessianKind::kGaussNewton).hess;
  EXPECT_LT((exact - gn).norm(), 1e-12);
  EXPECT_NEAR(exact(0, 0), 2.0 * 5000.0, 1e-9);
}

Vec8 random_state(Rng& rng) {
  Vec8 x;
  x << rng.uniform(0.5, 5.5), rng.uniform(0.5, 5.5), rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-1, 1),
      rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1);
  return x;
}

TEST(ArmCost, TerminalDerivativesMatchFiniteDifferences) {
  // The arm cost's terminal terms with their exact Hessians, and a quadratic terminal state cost.
  Mat8 W = Mat8::Zero();
  W.diagonal() << 0, 0, 0, 0, 0.5, 0.7, 0.2, 0.3;  // a terminal velocity cost
  W(4, 6) = 0.1;                                   // and an asymmetric entry
  Vec8 target;
  target << 0, 0, 0, 0, 0.1, -0.2, 0.3, 0.0;
  const StateQuadratic<HolonomicArm> state_term(W, target);
  ArmCost<HolonomicArm> arm = make_cost(ArmCostSettings{}, paper_obstacles(), HessianKind::kExact);
  arm.goal().set_goal(Vec2(3.1, 2.9));
  Cost<HolonomicArm> c = arm.cost();
  c.terminal.push_back(&state_term);
  Rng rng(99);
  for (int trial = 0; trial < 30; ++trial) {
    Vec8 x = random_state(rng);
    if (trial == 0) x.head<2>() = Vec2(1.62, 2.05);  // inside a hinge too
    Vec8 lx;
    Mat8 lxx;
    terminal_derivatives(c, x, lx, lxx);
    const double h = 1e-6;
    Vec8 fd_g;
    Mat8 fd_h;
    for (int i = 0; i < 8; ++i) {
      Vec8 a = x, b = x;
      a[i] += h;
      b[i] -= h;
      fd_g[i] = (terminal(c, a) - terminal(c, b)) / (2.0 * h);
      Vec8 ga, gb;
      Mat8 unused;
      terminal_derivatives(c, a, ga, unused);
      terminal_derivatives(c, b, gb, unused);
      fd_h.col(i) = (ga - gb) / (2.0 * h);
    }
    EXPECT_LT((lx - fd_g).norm(), 1e-6 * (1.0 + lx.norm())) << "trial " << trial;
    EXPECT_LT((lxx - fd_h).norm(), 1e-5 * (1.0 + lxx.norm())) << "trial " << trial;
  }
}

TEST(ArmCost, ArmExtensionByHandAndItsDerivativeByFiniteDifferences) {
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

TEST(ArmCost, ReachHingeByHandZeroWithinReachAndGradientByFiniteDifferences) {
  ArmCostSettings s;
  s.w_terminal = 0.0;  // the reach term alone (the base in the open: no hinge)
  s.w_reach = 10.0;
  s.reach_max = 0.6;
  ArmCost<HolonomicArm> arm = make_cost(s, {});
  arm.goal().set_goal(Vec2(0.0, 0.0));
  const Cost<HolonomicArm>& c = arm.cost();
  Vec8 x = Vec8::Zero();
  x.head<2>() = Vec2(3.0, 3.0);
  // theta2 = pi/2: r = sqrt(0.5), h = r - 0.6; value w h^2; dr/dtheta2 = -l1 l2 / r; the Gauss-Newton
  // second derivative 2 w dr^2 = 2 * 10 * 0.0625 / 0.5 = 2.5.
  x[rx::kTheta2] = M_PI / 2;
  const double h = std::sqrt(0.5) - 0.6;
  EXPECT_NEAR(terminal(c, x), 10.0 * h * h, 1e-14);
  Vec8 lx;
  Mat8 lxx;
  terminal_derivatives(c, x, lx, lxx);
  EXPECT_NEAR(lx[rx::kTheta2], 2.0 * 10.0 * h * (-0.25 / std::sqrt(0.5)), 1e-14);
  EXPECT_NEAR(lxx(rx::kTheta2, rx::kTheta2), 2.5, 1e-12);
  EXPECT_NEAR(lx.norm(), std::abs(lx[rx::kTheta2]), 1e-15);  // theta2 is all it depends on
  // Within reach (r = 0.5 at 2 pi / 3): nothing.
  x[rx::kTheta2] = 2.0 * M_PI / 3;
  EXPECT_EQ(terminal(c, x), 0.0);
  terminal_derivatives(c, x, lx, lxx);
  EXPECT_EQ(lx.norm(), 0.0);
  EXPECT_EQ(lxx.norm(), 0.0);
  // The gradient against central differences, with the goal term on too.
  ArmCostSettings s2 = s;
  s2.w_terminal = 100.0;
  ArmCost<HolonomicArm> arm2 = make_cost(s2, {});
  arm2.goal().set_goal(Vec2(3.4, 3.2));
  const Cost<HolonomicArm>& c2 = arm2.cost();
  for (double th : {0.2, 0.9, 1.6, -0.7}) {
    x[rx::kTheta2] = th;
    terminal_derivatives(c2, x, lx, lxx);
    for (int i = 0; i < 4; ++i) {
      Vec8 a = x, b = x;
      a[i] += 1e-6;
      b[i] -= 1e-6;
      const double fd = (terminal(c2, a) - terminal(c2, b)) / 2e-6;
      EXPECT_NEAR(lx[i], fd, 1e-6 * (1.0 + std::abs(fd))) << "theta2 " << th << " coordinate " << i;
    }
  }
}

TEST(ArmCost, GaussNewtonTerminalHessianIsExactAtZeroResidual) {
  // The dropped term is 2 w_T sum_k r_k d2 FK_k: zero when the end effector is on the goal.
  ArmCost<HolonomicArm> exact_cost = make_cost(ArmCostSettings{}, {}, HessianKind::kExact);
  ArmCost<HolonomicArm> gn_cost = make_cost(ArmCostSettings{}, {}, HessianKind::kGaussNewton);
  const auto derivatives = [](ArmCost<HolonomicArm>& cost, const Vec8& x, const Vec2& goal, Vec8& lx, Mat8& lxx) {
    cost.goal().set_goal(goal);
    terminal_derivatives(cost.cost(), x, lx, lxx);
  };
  Rng rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    Vec8 x = random_state(rng);
    x.head<2>() = Vec2(3.0, 3.0);  // clear of the walls
    const Vec2 goal = end_effector(RobotParams{}, x);
    Vec8 g1, g2;
    Mat8 exact, gn;
    derivatives(exact_cost, x, goal, g1, exact);
    derivatives(gn_cost, x, goal, g2, gn);
    EXPECT_LT(g1.norm(), 1e-12);
    EXPECT_LT((exact - gn).norm(), 1e-12 * (1.0 + exact.norm()));
    // And away from it they differ (so the option matters).
    derivatives(exact_cost, x, goal + Vec2(0.3, -0.2), g1, exact);
    derivatives(gn_cost, x, goal + Vec2(0.3, -0.2), g2, gn);
    EXPECT_GT((exact - gn).norm(), 1.0);
  }
}

}  // namespace
}  // namespace bc
