// Every shipped model and cost term through the finite-difference checker (derivative_check.hpp):
// the robots' Jacobians at many states and controls, every term of the arm cost for both robot
// models where it is active, and a dynamics with one wrong Jacobian entry, which the checker must
// catch (it can fail).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "planning/control/arm_cost.hpp"
#include "planning/control/derivative_check.hpp"
#include "planning/model/differential_arm.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGradientTolerance = 1e-6;
constexpr double kHessianTolerance = 1e-5;
constexpr double kPsdTolerance = -1e-9;

template <class Robot>
Robot make_robot(double dt = 0.1) {
  RobotParams p;
  p.drive = Robot::kDrive;
  return Robot(p, dt);
}

// A state with the base at `base`, link 1 at absolute angle a1, the elbow at theta2 and (for the
// differential base) the heading psi; the rates drawn at random.
HolonomicArm::State make_state(const HolonomicArm&, const Vec2& base, double, double a1, double theta2, Rng& rng) {
  HolonomicArm::State x;
  x << base, a1, theta2, rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0);
  return x;
}
DifferentialArm::State make_state(const DifferentialArm&, const Vec2& base, double psi, double a1, double theta2,
                                  Rng& rng) {
  DifferentialArm::State x;
  x << base, psi, a1 - psi, theta2, rng.uniform(-1.5, 1.5), rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0),
      rng.uniform(-2.0, 2.0);
  return x;
}

template <class Robot>
typename Robot::State random_state(const Robot& robot, Rng& rng) {
  return make_state(robot, Vec2(rng.uniform(0.5, 5.5), rng.uniform(0.5, 5.5)), rng.uniform(-kPi, kPi),
                    rng.uniform(-kPi, kPi), rng.uniform(-2.8, 2.8), rng);
}

template <class Robot>
typename Robot::Control random_control(const Robot& robot, Rng& rng) {
  const typename Robot::Control limit = robot.control_limit();
  typename Robot::Control u;
  for (int i = 0; i < Robot::kControls; ++i) u[i] = rng.uniform(-limit[i], limit[i]);
  return u;
}

void expect_gradient(const CostTermCheck& c, const std::string& where) {
  EXPECT_LE(c.gradient_x, kGradientTolerance) << where;
  EXPECT_LE(c.gradient_u, kGradientTolerance) << where;
}
void expect_exact_hessian(const CostTermCheck& c, const std::string& where) {
  EXPECT_LE(c.hessian_xx, kHessianTolerance) << where;
  EXPECT_LE(c.hessian_uu, kHessianTolerance) << where;
  EXPECT_LE(c.hessian_ux, kHessianTolerance) << where;
}
void expect_psd(const CostTermCheck& c, const std::string& where) { EXPECT_GE(c.min_eigenvalue, kPsdTolerance) << where; }

// ---------------------------------------------------------------------------------------------
// Dynamics.

TEST(DerivativeCheck, HolonomicArmJacobiansMatchDifferencesAtRandomStatesAndControls) {
  Rng rng(1);
  for (double dt : {0.1, 0.05, 0.2}) {
    const HolonomicArm robot = make_robot<HolonomicArm>(dt);
    for (int trial = 0; trial < 100; ++trial) {
      const HolonomicArm::State x = random_state(robot, rng);
      const HolonomicArm::Control u = random_control(robot, rng);
      const DynamicsCheck c = check_dynamics(robot, x, u);
      EXPECT_LT(c.A, 1e-6) << "dt " << dt << ", trial " << trial;
      EXPECT_LT(c.B, 1e-6) << "dt " << dt << ", trial " << trial;
    }
  }
}

TEST(DerivativeCheck, DifferentialArmJacobiansMatchDifferencesAllRoundTheCircleAtBothSpeedSigns) {
  Rng rng(2);
  int checks = 0;
  for (double dt : {0.1, 0.05}) {
    const DifferentialArm robot = make_robot<DifferentialArm>(dt);
    for (int k = 0; k < 36; ++k) {
      const double psi = -kPi + 2.0 * kPi * (k + rng.uniform()) / 36.0;
      for (double speed : {-1.7, -0.4, 0.0, 0.3, 1.6}) {
        DifferentialArm::State x = random_state(robot, rng);
        x[dx::kHeading] = psi;
        x[dx::kSpeed] = speed;
        const DifferentialArm::Control u = random_control(robot, rng);
        const DynamicsCheck c = check_dynamics(robot, x, u);
        EXPECT_LT(c.A, 1e-6) << "dt " << dt << ", psi " << psi << ", v " << speed;
        EXPECT_LT(c.B, 1e-6) << "dt " << dt << ", psi " << psi << ", v " << speed;
        ++checks;
      }
    }
  }
  EXPECT_EQ(checks, 360);
}

// DifferentialArm with one Jacobian entry off by 0.01: the checker must see it.
struct HeadingColumnOff : DifferentialArm {
  using DifferentialArm::DifferentialArm;
  void derivatives(const State& x, const Control& u, StateMatrix& A, ControlJacobian& B) const {
    DifferentialArm::derivatives(x, u, A, B);
    A(dx::kBaseX, dx::kHeading) += 0.01;
  }
};
struct ForwardRowOff : DifferentialArm {
  using DifferentialArm::DifferentialArm;
  void derivatives(const State& x, const Control& u, StateMatrix& A, ControlJacobian& B) const {
    DifferentialArm::derivatives(x, u, A, B);
    B(dx::kBaseY, 0) += 0.01;
  }
};

TEST(DerivativeCheck, CatchesADynamicsWithOneJacobianEntryOff) {
  RobotParams p;
  p.drive = Drive::kDifferential;
  const HeadingColumnOff wrong_a(p, 0.1);
  const ForwardRowOff wrong_b(p, 0.1);
  Rng rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const DifferentialArm::State x = random_state<DifferentialArm>(wrong_a, rng);
    const DifferentialArm::Control u = random_control<DifferentialArm>(wrong_a, rng);
    const DynamicsCheck a = check_dynamics(wrong_a, x, u);
    EXPECT_GT(a.A, 1e-3) << "trial " << trial;
    EXPECT_LT(a.B, 1e-6) << "trial " << trial;  // only the broken matrix is flagged
    EXPECT_FALSE(a.ok());
    const DynamicsCheck b = check_dynamics(wrong_b, x, u);
    EXPECT_LT(b.A, 1e-6) << "trial " << trial;
    EXPECT_GT(b.B, 1e-3) << "trial " << trial;
    EXPECT_FALSE(b.ok());
  }
}

// ---------------------------------------------------------------------------------------------
// Cost terms, for both robot models.

template <class Robot>
class CostTermDerivatives : public ::testing::Test {
 protected:
  using State = typename Robot::State;
  using Control = typename Robot::Control;
  Robot robot = make_robot<Robot>();
  // The paper's obstacles in its 6 m x 6 m world.
  std::vector<Rect> obstacles = {Rect{Vec2(2.0, 2.0), Vec2(0.4, 0.4)}, Rect{Vec2(4.0, 2.0), Vec2(0.4, 0.4)},
                                 Rect{Vec2(2.0, 4.0), Vec2(0.4, 0.4)}, Rect{Vec2(4.0, 4.0), Vec2(0.4, 0.4)}};
  Vec2 world = Vec2(6.0, 6.0);
  Rng rng{77};

  State at(const Vec2& base) {
    return make_state(robot, base, rng.uniform(-kPi, kPi), rng.uniform(-kPi, kPi), rng.uniform(-2.8, 2.8), rng);
  }
};

using Robots = ::testing::Types<HolonomicArm, DifferentialArm>;
struct RobotName {
  template <class T>
  static std::string GetName(int) {
    return T::kName;
  }
};
TYPED_TEST_SUITE(CostTermDerivatives, Robots, RobotName);

TYPED_TEST(CostTermDerivatives, ControlEffortIsExact) {
  const ControlEffort<TypeParam> term(1e-3);
  for (int trial = 0; trial < 50; ++trial) {
    const auto x = random_state(this->robot, this->rng);
    const auto u = random_control(this->robot, this->rng);
    const std::string where = "trial " + std::to_string(trial);
    const CostTermCheck c = check_cost_term<TypeParam>(term, 3, x, &u);
    expect_gradient(c, where);
    expect_exact_hessian(c, where);
    expect_psd(c, where);
  }
}

TYPED_TEST(CostTermDerivatives, BaseHingesNearAnObstacleFaceACornerAndTheWalls) {
  struct Place {
    const char* name;
    Vec2 base;
    ObstacleDistance metric;
    bool curved;  // the distance has curvature here: the Gauss-Newton Hessian is not the exact one
  };
  // Margin 0.25 + 0.05 m from the rectangle, or 0.3 m + the half diagonal 0.283 m from the centre.
  const std::vector<Place> places = {
      {"beside the right face of (2, 2)", Vec2(2.35, 2.05), ObstacleDistance::kRectangle, false},
      {"below the bottom face of (4, 4)", Vec2(3.95, 3.58), ObstacleDistance::kRectangle, false},
      {"inside the obstacle (2, 4)", Vec2(2.1, 4.05), ObstacleDistance::kRectangle, false},
      {"off the top-right corner of (2, 2)", Vec2(2.32, 2.31), ObstacleDistance::kRectangle, true},
      {"off the top-left corner of (4, 2)", Vec2(3.7, 2.27), ObstacleDistance::kRectangle, true},
      {"near the left wall", Vec2(0.27, 3.0), ObstacleDistance::kRectangle, false},
      {"in the bottom-right corner of the walls", Vec2(5.72, 0.29), ObstacleDistance::kRectangle, false},
      {"near the top wall", Vec2(3.0, 5.78), ObstacleDistance::kRectangle, false},
      {"near the centre of (2, 2), centre metric", Vec2(2.3, 1.55), ObstacleDistance::kCenter, true},
      {"near the centre of (4, 4), centre metric", Vec2(4.45, 4.3), ObstacleDistance::kCenter, true},
  };
  for (const Place& place : places) {
    for (HessianKind kind : {HessianKind::kExact, HessianKind::kGaussNewton}) {
      ArmCostSettings s;
      s.obstacle_distance = place.metric;
      s.base_hessian = kind;
      const BaseHinges hinges(this->robot.params().base_radius, s, this->obstacles, this->world);
      const BaseHingeTerm<TypeParam> term(hinges);
      for (int trial = 0; trial < 5; ++trial) {
        const auto x = this->at(place.base);
        const auto u = random_control(this->robot, this->rng);
        const std::string where = std::string(place.name) + (kind == HessianKind::kExact ? ", exact" : ", Gauss-Newton");
        ASSERT_GT(term.value(0, x, &u), 1.0) << where << ": the hinge is not active";
        for (const auto* control : {&u, static_cast<const typename TypeParam::Control*>(nullptr)}) {
          const CostTermCheck c = check_cost_term<TypeParam>(term, 0, x, control);
          expect_gradient(c, where);
          if (kind == HessianKind::kExact) {
            expect_exact_hessian(c, where);
          } else {
            expect_psd(c, where);
            // Where the distance is curved, the dropped term is seen: the checker tells them apart.
            if (place.curved) {
              EXPECT_GT(c.hessian_xx, 1e-3) << where;
            } else {
              expect_exact_hessian(c, where);
            }
          }
        }
      }
    }
  }
}

TYPED_TEST(CostTermDerivatives, EndEffectorGoalExactAndGaussNewton) {
  EndEffectorGoal<TypeParam> exact(this->robot, 100.0, HessianKind::kExact);
  EndEffectorGoal<TypeParam> gauss_newton(this->robot, 100.0, HessianKind::kGaussNewton);
  double largest_dropped = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const auto x = random_state(this->robot, this->rng);
    const std::string where = "trial " + std::to_string(trial);
    const double angle = this->rng.uniform(-kPi, kPi), miss = this->rng.uniform(0.3, 1.0);
    const Vec2 goal = this->robot.end_effector(x) + miss * Vec2(std::cos(angle), std::sin(angle));
    exact.set_goal(goal);
    const CostTermCheck e = check_cost_term<TypeParam>(exact, 40, x, nullptr);
    expect_gradient(e, where + ", exact");
    expect_exact_hessian(e, where + ", exact");

    gauss_newton.set_goal(goal);
    const CostTermCheck g = check_cost_term<TypeParam>(gauss_newton, 40, x, nullptr);
    expect_gradient(g, where + ", Gauss-Newton");
    expect_psd(g, where + ", Gauss-Newton");
    largest_dropped = std::max(largest_dropped, g.hessian_xx);

    // At zero residual the dropped curvature term vanishes: Gauss-Newton is exact there.
    gauss_newton.set_goal(this->robot.end_effector(x));
    const CostTermCheck z = check_cost_term<TypeParam>(gauss_newton, 40, x, nullptr);
    expect_gradient(z, where + ", Gauss-Newton at zero residual");
    expect_exact_hessian(z, where + ", Gauss-Newton at zero residual");
    expect_psd(z, where + ", Gauss-Newton at zero residual");
  }
  // Away from the goal the Gauss-Newton Hessian is not the exact one, and the checker sees it.
  EXPECT_GT(largest_dropped, 1e-2);
}

TYPED_TEST(CostTermDerivatives, ArmReachBeyondReachMax) {
  const ArmReach<TypeParam> term(this->robot, 10.0, 0.6);
  for (int trial = 0; trial < 50; ++trial) {
    // |theta2| <= 1.5: the extension sqrt(0.5 + 0.5 cos theta2) is at least 0.73 m > 0.6 m.
    const auto x = make_state(this->robot, Vec2(3.0, 3.0), this->rng.uniform(-kPi, kPi), this->rng.uniform(-kPi, kPi),
                              this->rng.uniform(-1.5, 1.5), this->rng);
    const std::string where = "trial " + std::to_string(trial);
    ASSERT_GT(term.value(40, x, nullptr), 0.0) << where;
    const CostTermCheck c = check_cost_term<TypeParam>(term, 40, x, nullptr);
    expect_gradient(c, where);
    expect_psd(c, where);
  }
}

TYPED_TEST(CostTermDerivatives, StateQuadraticIsExactForANonSymmetricWeight) {
  constexpr int n = TypeParam::kStates;
  using Matrix = typename TypeParam::StateMatrix;
  Matrix M, K;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      M(i, j) = this->rng.uniform(-1.0, 1.0);
      K(i, j) = this->rng.uniform(-1.0, 1.0);
    }
  // A positive definite part and an antisymmetric one, which the value ignores.
  const Matrix W = M * M.transpose() + 0.1 * Matrix::Identity() + (K - K.transpose());
  const auto target = random_state(this->robot, this->rng);
  const StateQuadratic<TypeParam> term(W, target);
  for (int trial = 0; trial < 30; ++trial) {
    const auto x = random_state(this->robot, this->rng);
    const std::string where = "trial " + std::to_string(trial);
    const CostTermCheck c = check_cost_term<TypeParam>(term, 40, x, nullptr);
    expect_gradient(c, where);
    expect_exact_hessian(c, where);
    expect_psd(c, where);
  }
}

TYPED_TEST(CostTermDerivatives, MovingDiscNearTheBaseAndNearEachLink) {
  const RobotParams& p = this->robot.params();
  const double margin = p.base_radius + 0.125 + 0.1;   // the planners' base margin
  const double arm_margin = 0.125 + 0.5 * kLinkWidth + 0.05;  // and the links'
  const double l2 = p.links[1] - p.gripper;
  MovingDisc<TypeParam> disc(this->robot, 10);
  MovingDisc<TypeParam> base_only(this->robot, 10);
  enum Where { kNearBase, kNearLink1, kNearLink2 };
  for (Where where : {kNearBase, kNearLink1, kNearLink2}) {
    for (int trial = 0; trial < 30; ++trial) {
      const double psi = this->rng.uniform(-kPi, kPi), a1 = this->rng.uniform(-kPi, kPi);
      const double theta2 = this->rng.uniform(-2.5, 2.5);
      const Vec2 base(3.0, 3.0);
      const auto x = make_state(this->robot, base, psi, a1, theta2, this->rng);
      const Vec2 dir1(std::cos(a1), std::sin(a1)), dir2(std::cos(a1 + theta2), std::sin(a1 + theta2));
      const Vec2 perp1(-dir1.y(), dir1.x()), perp2(-dir2.y(), dir2.x());
      const Vec2 elbow = base + p.links[0] * dir1;
      const double side = this->rng.uniform() < 0.5 ? -1.0 : 1.0;
      Vec2 c;
      if (where == kNearBase) {
        const double angle = this->rng.uniform(-kPi, kPi);
        c = base + this->rng.uniform(0.1, 0.4) * Vec2(std::cos(angle), std::sin(angle));
      } else if (where == kNearLink1) {
        c = base + 0.7 * p.links[0] * dir1 + side * 0.12 * perp1;
      } else {
        c = elbow + 0.5 * l2 * dir2 + side * 0.1 * perp2;
      }
      // The disc is at node 2 of a path; the others are far away.
      const std::vector<Vec2> path = {Vec2(-10.0, -10.0), Vec2(-10.0, -10.0), c, Vec2(-10.0, -10.0)};
      disc.set(path, margin, 5000.0, arm_margin);
      base_only.set(path, margin, 5000.0, 0.0);
      const std::string name = std::string(where == kNearBase ? "near the base" : where == kNearLink1 ? "near link 1" : "near link 2") +
                               ", trial " + std::to_string(trial);
      const double value = disc.value(2, x, nullptr);
      ASSERT_GT(value, 0.0) << name;
      if (where != kNearBase) {
        // The link's own hinge is active, not only the base's.
        EXPECT_GT(value - base_only.value(2, x, nullptr), 1.0) << name;
      }
      EXPECT_EQ(disc.value(1, x, nullptr), 0.0) << name;
      const CostTermCheck check = check_cost_term<TypeParam>(disc, 2, x, nullptr);
      expect_gradient(check, name);
      expect_psd(check, name);
    }
  }
}

}  // namespace
}  // namespace bc
