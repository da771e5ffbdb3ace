// The robot's linear model and forward kinematics against hand-worked values and finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "planning/model/robot_model.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

TEST(RobotModel, StepEqualsAxPlusBu) {
  Rng rng(7);
  Vec8 x;
  Eigen::Vector4d u;
  for (int i = 0; i < 8; ++i) x[i] = rng.uniform(-2, 2);
  for (int i = 0; i < 4; ++i) u[i] = rng.uniform(-2, 2);
  const Vec8 expected = robot_A(0.1) * x + robot_B(0.1) * u;
  EXPECT_LT((robot_step(x, u, 0.1) - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(RobotModel, SemiImplicitDoubleIntegratorByHand) {
  // From rest at 0 with a = 2 for one tick of 0.1 s: v = 0.2, q = 0.02 (v_new dt).
  const Vec8 x = robot_step(Vec8::Zero(), Eigen::Vector4d(2, 0, 0, 0), 0.1);
  EXPECT_NEAR(x[rx::kBaseVx], 0.2, 1e-15);
  EXPECT_NEAR(x[rx::kBaseX], 0.02, 1e-15);
}

TEST(RobotModel, ClampsEachAxisToItsLimit) {
  RobotParams p;  // 2 m/s^2 base, 6 rad/s^2 joints
  const Eigen::Vector4d u = clamp_control(p, Eigen::Vector4d(3.0, -5.0, 7.0, -1.0));
  EXPECT_EQ(u, Eigen::Vector4d(2.0, -2.0, 6.0, -1.0));
}

TEST(RobotModel, ForwardKinematicsByHand) {
  RobotParams p;
  Vec8 x = Vec8::Zero();
  x.head<2>() = Vec2(1.0, 2.0);
  x[rx::kTheta1] = M_PI / 2;  // link 1 straight up
  x[rx::kTheta2] = -M_PI / 2; // link 2 turned right: pointing +x
  const Vec2 e = end_effector(p, x);
  EXPECT_NEAR(e.x(), 1.5, 1e-15);
  EXPECT_NEAR(e.y(), 2.5, 1e-15);
  EXPECT_NEAR(elbow_position(p, x).y(), 2.5, 1e-15);
}

TEST(RobotModel, KinematicJacobianAndHessianMatchFiniteDifferences) {
  RobotParams p;
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    Vec8 x;
    for (int i = 0; i < 8; ++i) x[i] = rng.uniform(-3, 3);
    const Mat28 J = end_effector_jacobian(p, x);
    const EndEffectorHessian H = end_effector_hessian(p, x);
    const double h = 1e-6;
    for (int i = 0; i < 8; ++i) {
      Vec8 xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const Vec2 fd = (end_effector(p, xp) - end_effector(p, xm)) / (2 * h);
      EXPECT_NEAR(J(0, i), fd.x(), 1e-8);
      EXPECT_NEAR(J(1, i), fd.y(), 1e-8);
    }
    for (int a = 0; a < 2; ++a) {
      Vec8 xp = x, xm = x;
      xp[rx::kTheta1 + a] += h;
      xm[rx::kTheta1 + a] -= h;
      const Mat28 fd = (end_effector_jacobian(p, xp) - end_effector_jacobian(p, xm)) / (2 * h);
      for (int k = 0; k < 2; ++k) {
        for (int b = 0; b < 2; ++b) EXPECT_NEAR(H.h[k](a, b), fd(k, rx::kTheta1 + b), 1e-8);
      }
    }
  }
}

}  // namespace
}  // namespace bc
