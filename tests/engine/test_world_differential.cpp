// The World driving a differential base: its state follows the unicycle step exactly in free space,
// it never moves sideways, Box2D stops it at walls and obstacles (its forward speed then the body's
// velocity along its heading, against the closed form of a frictionless contact), its links sit at
// heading + theta1 and heading + theta1 + theta2 (found by the balloon they touch), and the state
// hash, set_robot and seeds see the heading.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/scene.hpp"
#include "engine/world.hpp"
#include "planning/model/differential_arm.hpp"
#include "planning/model/rng.hpp"
#include "planning/model/robot_state.hpp"

namespace bc {
namespace {

using State = DifferentialArm::State;
constexpr double kPi = 3.14159265358979323846;
// Box2D's slack at a stop (as in test_world.cpp): up to 3 linear slops inside, pushed back to one.
constexpr double kContactSlop = 0.02;  // m

// The paper scene with a differential base, no wind and a robot that passes through the balloon.
Scene differential_scene() {
  Scene s = paper_scene();
  s.robot.drive = Drive::kDifferential;
  s.wind.w_circular = s.wind.w_central = s.wind.w_obstacles = 0.0;
  s.wind.friction = 0.0;
  s.contacts.base_balloon = false;
  s.contacts.link_balloon = false;
  return s;
}

// A large empty world around the base, for long free runs.
Scene open_scene() {
  Scene s = differential_scene();
  s.world_size = Vec2(100.0, 100.0);
  s.obstacles.clear();
  s.robot.base = Vec2(50.0, 50.0);
  s.duration = 30.0;
  return s;
}

Vec4 random_command(Rng& rng, const Vec4& limit) {
  Vec4 u;
  for (int i = 0; i < 4; ++i) u[i] = rng.uniform(-limit[i], limit[i]);
  return u;
}

TEST(DifferentialWorld, StartsAtRestFacingTheScenesHeadingWithNineStates) {
  Scene scene = differential_scene();
  scene.robot.base = Vec2(1.5, 2.5);
  scene.robot.heading = 0.7;
  scene.robot.joints = Vec2(0.3, -0.4);
  const World world(scene, 1);
  const RobotState x = world.robot();
  ASSERT_EQ(x.size(), 9);
  EXPECT_EQ(x[dx::kBaseX], 1.5);
  EXPECT_EQ(x[dx::kBaseY], 2.5);
  EXPECT_EQ(x[dx::kHeading], 0.7);
  EXPECT_EQ(x[dx::kTheta1], 0.3);
  EXPECT_EQ(x[dx::kTheta2], -0.4);
  EXPECT_EQ(x.tail<4>(), Vec4::Zero());
  // FK by hand: link 1 at 0.7 + 0.3 = 1 rad, link 2 at 1 - 0.4 = 0.6 rad, both 0.5 m.
  const Vec2 ee = Vec2(1.5, 2.5) + 0.5 * Vec2(std::cos(1.0), std::sin(1.0)) + 0.5 * Vec2(std::cos(0.6), std::sin(0.6));
  EXPECT_LT((world.end_effector() - ee).norm(), 1e-12);
}

TEST(DifferentialWorld, FollowsTheUnicycleStepBitForBitInFreeSpace) {
  const Scene scene = open_scene();
  World world(scene, 3);
  const DifferentialArm model(scene.robot, scene.dt);
  State x = world.robot();
  Rng rng(17);
  double travelled = 0.0;
  for (int t = 0; t < 200; ++t) {
    const Vec4 u = random_command(rng, model.control_limit());
    const State next = model.step(x, u);
    travelled += (next.head<2>() - x.head<2>()).norm();
    x = next;
    world.step(u);
    ASSERT_EQ(State(world.robot()), x) << "tick " << t + 1;
  }
  std::printf("free run: %.2f m travelled, heading %.2f rad\n", travelled, x[dx::kHeading]);
  EXPECT_GT(travelled, 5.0);  // it did move, and turn
  EXPECT_GT(std::abs(x[dx::kHeading] - scene.robot.heading) + std::abs(x[dx::kTurnRate]), 0.5);
  EXPECT_EQ(world.contacts().total(), 0);
}

TEST(DifferentialWorld, CommandsBeyondTheLimitsAreClamped) {
  Scene scene = differential_scene();
  scene.robot.base = Vec2(3.0, 3.0);
  scene.robot.heading = 0.0;
  scene.robot.max_turn_accel = 4.0;
  World world(scene, 1);
  // Limits 2 m/s^2 forward, 4 rad/s^2 turning, 6 rad/s^2 per joint: (5, -9, 10, -0.5) acts as (2, -4, 6, -0.5).
  world.step(Vec4(5.0, -9.0, 10.0, -0.5));
  const RobotState x = world.robot();
  EXPECT_NEAR(x[dx::kSpeed], 0.2, 1e-14);
  EXPECT_NEAR(x[dx::kTurnRate], -0.4, 1e-14);
  EXPECT_NEAR(x[dx::kDTheta1], 0.6, 1e-14);
  EXPECT_NEAR(x[dx::kDTheta2], -0.05, 1e-14);
  EXPECT_NEAR(x[dx::kHeading], -0.04, 1e-14);
  // 0.02 m along the heading at the middle of the tick's turn, -0.02 rad.
  EXPECT_NEAR(x[dx::kBaseX], 3.0 + 0.02 * std::cos(-0.02), 1e-14);
  EXPECT_NEAR(x[dx::kBaseY], 3.0 + 0.02 * std::sin(-0.02), 1e-14);
}

TEST(DifferentialWorld, NeverMovesSidewaysInFreeSpace) {
  const Scene scene = open_scene();
  World world(scene, 5);
  Rng rng(23);
  const DifferentialArm model(scene.robot, scene.dt);
  double max_lateral = 0.0, max_lateral_start_heading = 0.0, travelled = 0.0;
  for (int t = 0; t < 250; ++t) {
    const RobotState a = world.robot();
    world.step(random_command(rng, model.control_limit()));
    const RobotState b = world.robot();
    const Vec2 d = b.head<2>() - a.head<2>();
    travelled += d.norm();
    // Sideways of the heading halfway through the tick's turn, (psi + psi') / 2.
    const double psi_m = 0.5 * (a[dx::kHeading] + b[dx::kHeading]);
    max_lateral = std::max(max_lateral, std::abs(d.dot(Vec2(-std::sin(psi_m), std::cos(psi_m)))));
    // Against the heading at the tick's start the arc's chord leans by half the turn: not zero.
    const double psi = a[dx::kHeading];
    max_lateral_start_heading =
        std::max(max_lateral_start_heading, std::abs(d.dot(Vec2(-std::sin(psi), std::cos(psi)))));
  }
  std::printf("sideways per tick: %.3g m (chord against the start heading %.3g m), %.2f m travelled\n",
              max_lateral, max_lateral_start_heading, travelled);
  EXPECT_GT(travelled, 5.0);
  EXPECT_LT(max_lateral, 1e-12);
  EXPECT_GT(max_lateral_start_heading, 1e-5);
}

TEST(DifferentialWorld, StopsHeadOnAtAWallAndAnObstacle) {
  struct Case {
    const char* name;
    Vec2 base;
    double heading;
    double stop_x;  // where the centre stops: the face minus the radius
    bool wall;
  };
  const double r = 0.25;
  // The left wall at x = 0 (facing -x); the obstacle at (2, 2), 0.4 m wide, face x = 1.8 (facing +x).
  for (const Case& c : {Case{"wall", Vec2(1.0, 3.0), kPi, r, true}, Case{"obstacle", Vec2(1.0, 2.0), 0.0, 1.8 - r, false}}) {
    SCOPED_TRACE(c.name);
    Scene scene = differential_scene();
    scene.robot.base = c.base;
    scene.robot.heading = c.heading;
    scene.robot.joints = Vec2(0.0, 0.0);  // the arm reaches over what stops the base
    World world(scene, 1);
    double max_speed_late = 0.0;
    for (int t = 0; t < 30; ++t) {
      world.step(Vec4(2.0, 0.0, 0.0, 0.0));  // full forward thrust throughout
      if (t >= 20) max_speed_late = std::max(max_speed_late, std::abs(world.robot()[dx::kSpeed]));
    }
    const RobotState x = world.robot();
    std::printf("%s: stopped at x %.4f (face - radius %.4f), speed %.3g m/s after 30 ticks of thrust\n", c.name,
                x[dx::kBaseX], c.stop_x, x[dx::kSpeed]);
    EXPECT_NEAR(x[dx::kBaseX], c.stop_x, kContactSlop);
    EXPECT_NEAR(x[dx::kBaseY], c.base.y(), 1e-4);
    // Free, it would be at 0.2 m/s per tick of thrust: 6 m/s. Stopped, the body's velocity along the
    // heading is what one tick of thrust adds before the contact takes it away again.
    EXPECT_LT(max_speed_late, 0.05);
    // The heading and turn rate are the model's, untouched by the contact.
    EXPECT_EQ(x[dx::kHeading], c.heading);
    EXPECT_EQ(x[dx::kTurnRate], 0.0);
    EXPECT_EQ(world.contacts().base_wall, c.wall ? 1 : 0);
    EXPECT_EQ(world.contacts().base_obstacle, c.wall ? 0 : 1);
  }
}

// Driven at 45 degrees into the left wall, the frictionless contact keeps the body's velocity along
// the wall: v_body = v' (d - (d . n) n) for the commanded v' = v + a dt along d, the wall's normal n.
// Its part along the heading d is v' (1 - (d . n)^2) = v' / 2: the new forward speed.
TEST(DifferentialWorld, SlidingAlongAWallItsForwardSpeedIsTheBodysVelocityAlongTheHeading) {
  Scene scene = differential_scene();
  scene.obstacles.clear();
  scene.robot.base = Vec2(0.6, 1.0);
  const double heading = 3.0 * kPi / 4.0;  // up and to the left, into the wall x = 0
  scene.robot.heading = heading;
  scene.robot.joints = Vec2(-kPi / 2, 0.0);  // the arm points away from the wall
  World world(scene, 1);
  const Vec2 d(std::cos(heading), std::sin(heading)), n(1.0, 0.0);
  const double a = 2.0, dt = scene.dt;
  int sliding = 0, since_contact = 0;
  double max_speed_err = 0.0, max_moved_err = 0.0, max_x_err = 0.0;
  for (int t = 0; t < 40; ++t) {
    const RobotState before = world.robot();
    world.step(Vec4(a, 0.0, 0.0, 0.0));
    const RobotState after = world.robot();
    if (world.contacts().base_wall == 0 || ++since_contact <= 2) continue;  // free, or the first ticks at the wall
    ++sliding;
    const double v_cmd = before[dx::kSpeed] + a * dt;
    const double expected = v_cmd * (1.0 - d.dot(n) * d.dot(n));
    max_speed_err = std::max(max_speed_err, std::abs(after[dx::kSpeed] - expected));
    // The body moved by its velocity over the tick: the forward speed is that displacement along d.
    const double moved = (after.head<2>() - before.head<2>()).dot(d) / dt;
    max_moved_err = std::max(max_moved_err, std::abs(after[dx::kSpeed] - moved));
    max_x_err = std::max(max_x_err, std::abs(after[dx::kBaseX] - scene.robot.base_radius));
    EXPECT_EQ(after[dx::kHeading], heading);
  }
  std::printf("sliding along the wall for %d ticks: |speed - v'/2| <= %.3g, |speed - displacement . d / dt| <= %.3g, "
              "|x - radius| <= %.3g\n",
              sliding, max_speed_err, max_moved_err, max_x_err);
  ASSERT_GE(sliding, 20);
  EXPECT_LT(max_speed_err, 1e-4);
  EXPECT_LT(max_moved_err, 1e-3);
  EXPECT_LT(max_x_err, kContactSlop);
  EXPECT_EQ(world.contacts().base_wall, 1);
  // It slid: the base climbed the wall although it never faced up it.
  EXPECT_GT(world.robot()[dx::kBaseY], 1.8);
}

// The link bodies' absolute angles include the heading: a resting balloon on the line of link 1 at
// heading + theta1 is touched at once; one where link 1 would lie without the heading is not.
TEST(DifferentialWorld, LinksLieAtTheHeadingPlusTheirJointAngles) {
  for (const bool on_link : {true, false}) {
    Scene scene = differential_scene();
    scene.obstacles.clear();
    scene.contacts.link_balloon = true;
    scene.robot.base = Vec2(3.0, 3.0);
    scene.robot.heading = kPi / 2;           // facing +y
    scene.robot.joints = Vec2(0.0, kPi / 2);  // link 1 along the heading, link 2 turned left of it
    // Link 1 runs from (3, 3) to (3, 3.5) with the heading; it would run to (3.5, 3) without.
    const Vec2 at = on_link ? Vec2(3.0, 3.4) : Vec2(3.4, 3.0);
    scene.balloon.start = Vec4(at.x(), at.y(), 0.0, 0.0);
    scene.balloon.radius = 0.05;
    World world(scene, 1);
    world.step(Vec4::Zero());
    EXPECT_EQ(world.contacts().link_balloon, on_link ? 1 : 0) << (on_link ? "on link 1" : "off it");
    // FK by hand: elbow (3, 3.5), link 2 at pi: the end effector at (2.5, 3.5).
    EXPECT_LT((world.end_effector() - Vec2(2.5, 3.5)).norm(), 1e-12);
  }
}

std::uint64_t hash_after(const Scene& scene, std::uint64_t seed, int ticks) {
  World world(scene, seed);
  const DifferentialArm model(scene.robot, scene.dt);
  Rng rng(seed + 100);
  for (int t = 0; t < ticks; ++t) world.step(random_command(rng, model.control_limit()));
  return world.state_hash();
}

TEST(DifferentialWorld, OneSeedGivesOneHashAnotherSeedAnother) {
  Scene scene = paper_scene();
  scene.robot.drive = Drive::kDifferential;
  scene.wind.turbulence = 0.5;
  EXPECT_EQ(hash_after(scene, 7, 60), hash_after(scene, 7, 60));
  EXPECT_NE(hash_after(scene, 7, 60), hash_after(scene, 8, 60));
}

TEST(DifferentialWorld, StateHashAndSetRobotSeeTheHeading) {
  Scene scene = differential_scene();
  World a(scene, 9), b(scene, 9);
  EXPECT_EQ(a.state_hash(), b.state_hash());
  RobotState x = b.robot();
  x[dx::kHeading] += 1e-3;
  b.set_robot(x);
  EXPECT_NE(a.state_hash(), b.state_hash());
  EXPECT_EQ(b.robot(), x);
  // set_robot places the arm too: the end effector turned with the base, about the base centre.
  const Vec2 base = scene.robot.base;
  const double turned = std::atan2((b.end_effector() - base).y(), (b.end_effector() - base).x()) -
                        std::atan2((a.end_effector() - base).y(), (a.end_effector() - base).x());
  EXPECT_NEAR(turned, 1e-3, 1e-12);
  // The same state set on another world gives the same hash.
  World c(scene, 9);
  c.set_robot(x);
  EXPECT_EQ(b.state_hash(), c.state_hash());
  // A holonomic state (8 entries) is refused, naming both sizes.
  const Vec8 holonomic = Vec8::Zero();
  try {
    a.set_robot(holonomic);
    ADD_FAILURE() << "an 8-entry state was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("8 entries"), std::string::npos) << what;
    EXPECT_NE(what.find("expected 9"), std::string::npos) << what;
  }
  World holo(paper_scene(), 1);
  EXPECT_THROW(holo.set_robot(x), std::invalid_argument);
  EXPECT_EQ(holo.robot().size(), 8);
}

}  // namespace
}  // namespace bc
