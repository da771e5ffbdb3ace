// The robot's own bodies in the balloon's filter: the reflection off a moving wall worked by hand,
// and the covariance grown along the contact normal only.
#include <gtest/gtest.h>

#include <cmath>

#include "planning/estimation/ekf.hpp"
#include "planning/estimation/robot_contact.hpp"
#include "estimation/still_air.hpp"

namespace bc {
namespace {

constexpr double kBalloonRadius = 0.125;
constexpr double kRestitution = 0.5;

// The base alone, at the origin, moving at v (the links folded out of the way, far off).
RobotBodies base_only(const Vec2& v) {
  RobotBodies b;
  b.parts[0] = {Vec2::Zero(), Vec2::Zero(), v, v, 0.25};
  for (int i = 1; i < 3; ++i) b.parts[i] = {Vec2(50, 50), Vec2(51, 50), Vec2::Zero(), Vec2::Zero(), 0.02};
  return b;
}

Mat4 small_cov() { return 1e-4 * Mat4::Identity(); }

TEST(RobotContact, BodiesFollowTheArmAndStopLinkTwoWhereTheGripperBegins) {
  const RobotParams robot;  // links 0.5, gripper 0.2, base radius 0.25
  Vec8 x = Vec8::Zero();
  x.head<4>() << 1.0, 2.0, 0.0, 0.0;  // the arm stretched along +x
  Vec8 prev = x;
  prev[0] -= 0.05;  // the base moved 5 cm in the tick of 0.1 s
  const RobotBodies b = robot_bodies(robot, x, prev, 0.1);
  EXPECT_EQ(b.parts[0].a, Vec2(1.0, 2.0));
  EXPECT_DOUBLE_EQ(b.parts[0].radius, 0.25);
  EXPECT_NEAR((b.parts[0].va - Vec2(0.5, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((b.parts[1].b - Vec2(1.5, 2.0)).norm(), 0.0, 1e-12);  // the elbow
  EXPECT_NEAR((b.parts[2].b - Vec2(1.8, 2.0)).norm(), 0.0, 1e-12);  // 0.5 - 0.2 beyond it
  EXPECT_NEAR((b.parts[2].vb - Vec2(0.5, 0.0)).norm(), 0.0, 1e-12);
}

TEST(RobotContact, ABalloonDrivenIntoTheRestingBaseBouncesWithTheRestitution) {
  // Centre 0.35 m from the base's: 0.025 m inside the contact distance 0.25 + 0.125, moving at
  // -1 m/s along the normal +x. Pushed out to 0.375 m; v_n -> -e v_n = +0.5; v_t kept.
  Vec4 z(0.35, 0.0, -1.0, 0.3);
  Mat4 P = small_cov();
  const int touched = apply_robot_contacts(base_only(Vec2::Zero()), kBalloonRadius, kRestitution, {}, z, P);
  EXPECT_EQ(touched, 1);
  EXPECT_NEAR(z[0], 0.375, 1e-12);
  EXPECT_NEAR(z[1], 0.0, 1e-12);
  EXPECT_NEAR(z[2], 0.5, 1e-12);
  EXPECT_NEAR(z[3], 0.3, 1e-12);
  // Position noise 4 c^2 = 4 * 0.025^2 = 0.0025 along x only.
  EXPECT_NEAR(P(0, 0), 1e-4 + 0.0025, 1e-12);
  EXPECT_NEAR(P(1, 1), 1e-4, 1e-15);
  EXPECT_GT(P(2, 2), 1e-4);
  EXPECT_NEAR(P(3, 3), 1e-4, 1e-15);
}

TEST(RobotContact, AMovingBaseKnocksARestingBalloonOnAtOnePlusETimesItsSpeed) {
  // The base moves at +0.5 m/s into a balloon at rest: relative v_n = -0.5, so
  // v_n' = v_n - (1 + e)(v_n - v_base,n) = 0 + 1.5 * 0.5 = 0.75 m/s.
  Vec4 z(0.36, 0.0, 0.0, 0.0);
  Mat4 P = small_cov();
  apply_robot_contacts(base_only(Vec2(0.5, 0.0)), kBalloonRadius, kRestitution, {}, z, P);
  EXPECT_NEAR(z[2], 0.75, 1e-12);
  EXPECT_NEAR(z[3], 0.0, 1e-12);
}

TEST(RobotContact, ABalloonMovingAwayIsPushedOutButNotReflected) {
  Vec4 z(0.36, 0.0, 0.4, 0.0);
  Mat4 P = small_cov();
  apply_robot_contacts(base_only(Vec2::Zero()), kBalloonRadius, kRestitution, {}, z, P);
  EXPECT_NEAR(z[0], 0.375, 1e-12);
  EXPECT_NEAR(z[2], 0.4, 1e-12);
}

TEST(RobotContact, AFarBalloonIsLeftBitForBit) {
  const Vec4 z0(1.5, 0.2, -1.0, 0.0);  // 1.1 m clear, sigma 1 cm
  Vec4 z = z0;
  Mat4 P = small_cov();
  EXPECT_EQ(apply_robot_contacts(base_only(Vec2::Zero()), kBalloonRadius, kRestitution, {}, z, P), 0);
  EXPECT_EQ(z, z0);
  EXPECT_EQ(P, small_cov());
}

TEST(RobotContact, APossibleContactGrowsTheVelocityVarianceAlongTheNormalOnly) {
  // Mean clear by one sigma (0.1 m) of the base along +y, approaching at 1 m/s: the truth touches
  // with probability Phi(-1) = 0.1587, and would be reflected; the mean stays.
  const Vec4 z0(0.0, 0.475, 0.2, -1.0);
  Vec4 z = z0;
  Mat4 P = 0.01 * Mat4::Identity();
  EXPECT_EQ(apply_robot_contacts(base_only(Vec2::Zero()), kBalloonRadius, kRestitution, {}, z, P), 0);
  EXPECT_EQ(z, z0);
  EXPECT_DOUBLE_EQ(P(2, 2), 0.01);  // tangential
  EXPECT_DOUBLE_EQ(P(0, 0), 0.01);
  EXPECT_DOUBLE_EQ(P(1, 1), 0.01);
  // Added along y: q (1 + e)^2 E[min(v_n, 0)^2], v_n ~ N(-1, 0.01): E = (1 + 0.01) Phi(10) + 0.1 phi(10)
  // = 1.01 to 1e-20; q = Phi(-1) = 0.158655.
  EXPECT_NEAR(P(3, 3) - 0.01, 0.158655254 * 2.25 * 1.01, 1e-6);
}

TEST(RobotContact, TheFilterStepFoldsTheBounceInBeforeTheUpdate) {
  // Still air, an open 6 x 6 m world. The filter starts on an exact observation of a balloon at
  // (3.36, 3) moving at -1 m/s towards a base at (3, 3); its next prediction (3.26, 3) lies inside
  // the base. Given the bodies, the step reflects it first: the estimate ends outside, moving
  // away, and the tick is counted.
  BalloonMap map;
  map.world_size = Vec2(6.0, 6.0);
  const BalloonModel model(test::still_air(), map, 0.1);
  EkfSettings settings;
  settings.observation_noise = 0.0;  // sigma at its 1 mm floor: the observations are near exact
  BalloonEkf ekf(model, settings);
  ekf.reset(-1.0);
  RobotBodies bodies = base_only(Vec2::Zero());
  for (MovingCapsule& part : bodies.parts) {
    part.a += Vec2(3.0, 3.0);
    part.b += Vec2(3.0, 3.0);
  }
  ekf.step(Vec4(3.36, 3.0, -1.0, 0.0), Vec2(3.0, 3.0), bodies);  // initialises
  // The truth bounced: at 3.375 + 0.05 after the tick, v = +0.5. Observed so.
  ekf.step(Vec4(3.425, 3.0, 0.5, 0.0), Vec2(3.0, 3.0), bodies);
  EXPECT_EQ(ekf.stats().robot_contact_ticks, 1);
  EXPECT_GT(ekf.z()[0], 3.375);
  EXPECT_GT(ekf.z()[2], 0.0);
  EXPECT_EQ(ekf.stats().kalman.rejected_gate, 0);  // the bounce made the observation expected
}

}  // namespace
}  // namespace bc
