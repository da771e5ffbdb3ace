// The Box2D world against independent computations: the reference trajectories and a double-precision
// Euler integration of the wind field, the robot's linear model written as matrices, hand-worked
// clamps, contacts and catches, the empirical spread of the observation noise, and bit-level
// determinism (World against itself and against BalloonOnlyWorld).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "engine/calm_scene.hpp"
#include "engine/scene.hpp"
#include "engine/world.hpp"
#include "planning/model/rng.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/model/wind_field.hpp"

namespace bc {
namespace {

const Eigen::Vector4d kZeroU = Eigen::Vector4d::Zero();
constexpr double kPi = 3.14159265358979323846;

using test::calm;

// The robot never meets the balloon (it passes through).
Scene robot_ignores_balloon(Scene s) {
  s.contacts.base_balloon = false;
  s.contacts.link_balloon = false;
  return s;
}

// Distance from p to the rectangle r (0 inside).
double distance_to_rect(const Vec2& p, const Rect& r) {
  const Vec2 d = ((p - r.center).cwiseAbs() - 0.5 * r.size).cwiseMax(0.0);
  return d.norm();
}

bool inside_rect(const Vec2& p, const Rect& r) {
  return ((p - r.center).cwiseAbs() - 0.5 * r.size).maxCoeff() < 0.0;
}

// tests/data/balloon-trajectory-reference.csv: start -> the 81 states of ticks 0..80.
std::map<int, std::vector<Vec4>> read_reference_trajectories() {
  std::ifstream in(std::string(BC_TEST_DATA_DIR) + "/balloon-trajectory-reference.csv");
  EXPECT_TRUE(in.good()) << "cannot open the reference CSV";
  std::map<int, std::vector<Vec4>> out;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      EXPECT_EQ(line, "start,tick,x,y,vx,vy");
      header = false;
      continue;
    }
    std::istringstream row(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(row, cell, ',')) v.push_back(std::stod(cell));
    EXPECT_EQ(v.size(), 6u);
    const int start = static_cast<int>(v[0]), tick = static_cast<int>(v[1]);
    auto& traj = out[start];
    EXPECT_EQ(static_cast<int>(traj.size()), tick) << "rows out of order";
    traj.push_back(Vec4(v[2], v[3], v[4], v[5]));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Free flight

TEST(WorldFreeFlight, FollowsReferenceCsvAndDoubleEulerOver80Ticks) {
  const auto refs = read_reference_trajectories();
  ASSERT_EQ(refs.size(), 3u);
  double max_err_csv = 0.0, max_err_euler = 0.0, max_vel_err_csv = 0.0, euler_vs_csv = 0.0;
  for (const auto& [start, ref] : refs) {
    ASSERT_EQ(ref.size(), 81u);
    Scene scene = robot_ignores_balloon(paper_scene());
    scene.balloon.start = ref[0];
    World world(scene, 1);
    const WindField field = make_wind_field(scene);

    // Our own semi-implicit Euler in double precision: v += a dt; p += v dt.
    Vec4 z = ref[0];
    for (int t = 1; t <= 80; ++t) {
      const Vec2 a = wind_accel(field, scene.obstacles, scene.wind.phi, z);
      z.tail<2>() += a * scene.dt;
      z.head<2>() += z.tail<2>() * scene.dt;
      world.step(kZeroU);
      const Vec4 b = world.balloon();
      max_err_csv = std::max(max_err_csv, (b.head<2>() - ref[t].head<2>()).norm());
      max_vel_err_csv = std::max(max_vel_err_csv, (b.tail<2>() - ref[t].tail<2>()).norm());
      max_err_euler = std::max(max_err_euler, (b.head<2>() - z.head<2>()).norm());
      euler_vs_csv = std::max(euler_vs_csv, (z - ref[t]).cwiseAbs().maxCoeff());
    }
    EXPECT_EQ(world.contacts().total(), 0) << "start " << start << " touched something";
  }
  std::printf("free flight: max position error vs CSV %.3g m (velocity %.3g m/s), vs double Euler %.3g m;"
              " our Euler vs CSV %.3g\n",
              max_err_csv, max_vel_err_csv, max_err_euler, euler_vs_csv);
  // Float storage of the state (about 2e-7 m at 4 m) compounds over 80 ticks; 1e-5 m leaves a
  // margin of a few times the measured error and is ten times tighter than the issue asks.
  EXPECT_LT(max_err_csv, 1e-5);
  EXPECT_LT(max_err_euler, 1e-5);
  EXPECT_LT(max_vel_err_csv, 1e-5);
  // The CSV is the same integration done elsewhere: it must agree with ours to double rounding.
  EXPECT_LT(euler_vs_csv, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Robot

TEST(WorldRobot, FollowsAxPlusBuInOpenSpaceOver100RandomCommands) {
  Scene scene = robot_ignores_balloon(paper_scene());
  scene.world_size = Vec2(40.0, 40.0);
  scene.obstacles.clear();
  scene.robot.base = Vec2(20.0, 20.0);
  scene.duration = 12.0;
  World world(scene, 3);
  const Mat8 A = robot_A(scene.dt);
  const Mat84 B = robot_B(scene.dt);
  const Eigen::Vector4d lim = robot_control_limit(scene.robot);
  Vec8 x = world.robot();
  Rng rng(99);
  double max_err = 0.0, max_ee_err = 0.0;
  for (int t = 0; t < 100; ++t) {
    Eigen::Vector4d u;
    for (int i = 0; i < 4; ++i) u[i] = rng.uniform(-lim[i], lim[i]);
    x = A * x + B * u;
    world.step(u);
    max_err = std::max(max_err, (world.robot() - x).cwiseAbs().maxCoeff());
    // FK by hand.
    const double t1 = x[rx::kTheta1], t12 = x[rx::kTheta1] + x[rx::kTheta2];
    const Vec2 ee = x.head<2>() + 0.5 * Vec2(std::cos(t1), std::sin(t1)) + 0.5 * Vec2(std::cos(t12), std::sin(t12));
    max_ee_err = std::max(max_ee_err, (world.end_effector() - ee).norm());
  }
  std::printf("robot tracking: max |x - (A x + B u)| over 100 ticks %.3g, end effector %.3g m\n", max_err,
              max_ee_err);
  EXPECT_LT(max_err, 1e-9);
  EXPECT_LT(max_ee_err, 1e-9);
  EXPECT_EQ(world.contacts().total(), 0);
}

TEST(WorldRobot, CommandsBeyondTheLimitsAreClamped) {
  Scene scene = robot_ignores_balloon(calm(paper_scene()));
  scene.robot.base = Vec2(3.0, 3.0);
  scene.robot.joints = Vec2(0.5, 1.0);
  World world(scene, 1);
  // Limits 2 m/s^2 and 6 rad/s^2: (5, -3, 10, -0.5) acts as (2, -2, 6, -0.5).
  world.step(Eigen::Vector4d(5.0, -3.0, 10.0, -0.5));
  const Vec8 x = world.robot();
  EXPECT_NEAR(x[rx::kBaseVx], 0.2, 1e-12);
  EXPECT_NEAR(x[rx::kBaseVy], -0.2, 1e-12);
  EXPECT_NEAR(x[rx::kDTheta1], 0.6, 1e-12);
  EXPECT_NEAR(x[rx::kDTheta2], -0.05, 1e-12);
  EXPECT_NEAR(x[rx::kBaseX], 3.02, 1e-12);
  EXPECT_NEAR(x[rx::kBaseY], 2.98, 1e-12);
  EXPECT_NEAR(x[rx::kTheta1], 0.56, 1e-12);
  EXPECT_NEAR(x[rx::kTheta2], 0.995, 1e-12);
}

// The slack Box2D leaves at a stop: its continuous collision halts a body up to 3 linear slops
// (0.015 m) inside the surface, and the position solver pushes it back to within one slop.
constexpr double kContactSlop = 0.02;  // m

TEST(WorldRobot, BaseStopsAtAnObstacleWhileTheArmPassesOverIt) {
  Scene scene = robot_ignores_balloon(calm(paper_scene()));
  scene.robot.base = Vec2(2.0, 1.0);
  scene.robot.joints = Vec2(kPi / 2, 0.0);  // the arm points up, across the obstacle at (2, 2)
  World world(scene, 1);
  const Rect& obstacle = scene.obstacles[0];
  ASSERT_NEAR(obstacle.center.x(), 2.0, 0.0);
  ASSERT_NEAR(obstacle.center.y(), 2.0, 0.0);
  const double radius = scene.robot.base_radius;
  // Full thrust up, and the joints swinging: they must follow their own double integrator exactly.
  const Eigen::Vector4d u(0.0, 2.0, 1.0, -2.0);
  Vec2 q = scene.robot.joints, dq = Vec2::Zero();
  double min_clearance = 1e9;
  for (int t = 0; t < 30; ++t) {
    world.step(u);
    dq += u.tail<2>() * scene.dt;
    q += dq * scene.dt;
    const Vec8 x = world.robot();
    const Vec2 p = x.head<2>();
    EXPECT_FALSE(inside_rect(p, obstacle)) << "tick " << t + 1;
    min_clearance = std::min(min_clearance, distance_to_rect(p, obstacle));
    EXPECT_NEAR(x[rx::kTheta1], q[0], 1e-12);
    EXPECT_NEAR(x[rx::kTheta2], q[1], 1e-12);
    EXPECT_NEAR(x[rx::kDTheta1], dq[0], 1e-12);
    EXPECT_NEAR(x[rx::kDTheta2], dq[1], 1e-12);
  }
  const Vec8 x = world.robot();
  std::printf("base into obstacle: min clearance %.4f m (radius %.3f), final y %.4f vy %.4f\n", min_clearance,
              radius, x[rx::kBaseY], x[rx::kBaseVy]);
  EXPECT_GE(min_clearance, radius - kContactSlop);
  // Stopped at the face y = 1.8, pressing on it: it stays there, barely moving.
  EXPECT_NEAR(x[rx::kBaseY], 1.8 - radius, kContactSlop);
  EXPECT_NEAR(x[rx::kBaseX], 2.0, 1e-4);
  EXPECT_LT(std::abs(x[rx::kBaseVy]), 1e-3);  // the state is read back from the stopped body
  // One base-obstacle contact, and nothing for the arm lying across the obstacle.
  EXPECT_EQ(world.contacts().base_obstacle, 1);
  EXPECT_EQ(world.contacts().total(), 1);
}

TEST(WorldRobot, AFastBaseDoesNotTunnelThroughAnObstacle) {
  // 8 m/s is 0.8 m per tick, twice the obstacle's thickness: only continuous collision stops it.
  Scene scene = robot_ignores_balloon(calm(paper_scene()));
  scene.robot.base = Vec2(2.0, 1.0);
  World world(scene, 1);
  Vec8 x = world.robot();
  x[rx::kBaseVy] = 8.0;
  world.set_robot(x);
  for (int t = 0; t < 5; ++t) world.step(kZeroU);
  EXPECT_LT(world.robot()[rx::kBaseY], 1.8 - scene.robot.base_radius + kContactSlop);
  EXPECT_GT(world.robot()[rx::kBaseY], 1.8 - scene.robot.base_radius - kContactSlop);
  EXPECT_EQ(world.contacts().base_obstacle, 1);
}

// A wind too strong for the step: the force overflows Box2D's floats on the first tick. The World
// throws rather than go on with a NaN balloon (found by fuzz_scene; its input is in the corpus).
TEST(WorldDivergence, ANonFiniteBalloonStopsTheWorldWithOneLineNamingTheTick) {
  Scene s = paper_scene();
  s.wind.phi = -1.2e44;
  World w(s, 1);
  try {
    w.step(Eigen::Vector4d::Zero());
    FAIL() << "stepped on with balloon " << w.balloon().transpose();
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("tick 1: the balloon's state is no longer finite", 0), 0u) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
  // The paper's own wind steps on for the whole episode.
  World ok(paper_scene(), 1);
  while (!ok.done()) ok.step(Eigen::Vector4d::Zero());
  EXPECT_TRUE(ok.balloon().allFinite());
}

TEST(WorldRobot, BaseStopsAtAWall) {
  Scene scene = robot_ignores_balloon(calm(paper_scene()));
  scene.robot.base = Vec2(1.0, 3.0);
  scene.robot.joints = Vec2(kPi, 0.0);  // the arm reaches out over the wall
  World world(scene, 1);
  const double radius = scene.robot.base_radius;
  double min_x = 1e9;
  for (int t = 0; t < 30; ++t) {
    world.step(Eigen::Vector4d(-2.0, 0.0, 0.0, 0.0));
    min_x = std::min(min_x, world.robot()[rx::kBaseX]);
  }
  std::printf("base into wall: min centre x %.4f m (radius %.3f)\n", min_x, radius);
  EXPECT_GE(min_x, radius - kContactSlop);
  EXPECT_NEAR(world.robot()[rx::kBaseX], radius, kContactSlop);
  EXPECT_NEAR(world.robot()[rx::kBaseY], 3.0, 1e-4);
  EXPECT_EQ(world.contacts().base_wall, 1);
  EXPECT_EQ(world.contacts().total(), 1);
}

TEST(WorldRobot, ContactsOffLetTheBasePassThroughAnObstacle) {
  Scene scene = robot_ignores_balloon(calm(paper_scene()));
  scene.contacts.base_obstacle = false;
  scene.robot.base = Vec2(2.0, 1.0);
  World world(scene, 1);
  Vec8 x = world.robot();
  for (int t = 0; t < 20; ++t) {
    world.step(Eigen::Vector4d(0.0, 2.0, 0.0, 0.0));
    x = robot_step(x, Eigen::Vector4d(0.0, 2.0, 0.0, 0.0), scene.dt);
  }
  EXPECT_NEAR(world.robot()[rx::kBaseY], x[rx::kBaseY], 1e-12);  // 1 + 0.02 * 210 = 5.2: through it
  EXPECT_NEAR(x[rx::kBaseY], 5.2, 1e-9);
  EXPECT_EQ(world.contacts().total(), 0);
}

// ---------------------------------------------------------------------------------------------
// Balloon contacts

TEST(WorldBalloon, BouncesOffAnObstacleWithItsRestitution) {
  for (const double e : {0.5, 0.8, 0.0}) {
    Scene scene = robot_ignores_balloon(calm(paper_scene()));
    scene.balloon.restitution = e;
    scene.balloon.start = Vec4(1.0, 2.0, 1.0, 0.0);  // towards the face x = 1.8 of the obstacle at (2, 2)
    World world(scene, 1);
    double max_x = 0.0;
    for (int t = 0; t < 15; ++t) {
      world.step(kZeroU);
      max_x = std::max(max_x, world.balloon().x());
    }
    const Vec4 z = world.balloon();
    std::printf("bounce e=%.1f: vx after %.4f (expected %.4f), deepest centre x %.4f (contact at %.4f)\n", e,
                z[2], -e * 1.0, max_x, 1.8 - scene.balloon.radius);
    EXPECT_NEAR(z[2], -e, 0.02);
    EXPECT_NEAR(z[3], 0.0, 1e-4);
    EXPECT_LE(max_x, 1.8 - scene.balloon.radius + kContactSlop);
    EXPECT_EQ(world.contacts().balloon_obstacle, 1);
    EXPECT_EQ(world.contacts().total(), 1);
  }
}

TEST(WorldBalloon, BouncesOffAWall) {
  Scene scene = robot_ignores_balloon(calm(paper_scene()));
  scene.balloon.start = Vec4(5.0, 3.0, 2.0, 0.0);  // towards the right wall, x = 6
  World world(scene, 1);
  for (int t = 0; t < 10; ++t) world.step(kZeroU);
  EXPECT_NEAR(world.balloon()[2], -1.0, 0.04);
  EXPECT_LE(world.balloon().x(), 6.0 - scene.balloon.radius);
  EXPECT_EQ(world.contacts().balloon_wall, 1);
  EXPECT_EQ(world.contacts().total(), 1);
}

TEST(WorldBalloon, BaseAndLinkContactsAreCounted) {
  // A base driven into a resting balloon pushes it along.
  {
    Scene scene = calm(paper_scene());
    scene.obstacles.clear();
    scene.robot.base = Vec2(1.0, 3.0);
    scene.robot.joints = Vec2(kPi, 0.0);  // the arm points away from the balloon
    scene.balloon.start = Vec4(2.0, 3.0, 0.0, 0.0);
    World world(scene, 1);
    world.step(Eigen::Vector4d(2.0, 0.0, 0.0, 0.0));
    for (int t = 0; t < 40; ++t) world.step(kZeroU);  // at 0.2 m/s, about 3 ticks to close the gap
    EXPECT_EQ(world.contacts().base_balloon, 1);
    EXPECT_EQ(world.contacts().total(), 1);
    EXPECT_GT(world.balloon().x(), 2.0 + 0.05);
  }
  // A link swept through a resting balloon.
  {
    Scene scene = calm(paper_scene());
    scene.obstacles.clear();
    scene.robot.base = Vec2(3.0, 3.0);
    scene.robot.joints = Vec2(0.0, 0.0);
    scene.balloon.start = Vec4(3.6, 3.4, 0.0, 0.0);  // above link 2, 0.4 m up
    World world(scene, 1);
    world.step(Eigen::Vector4d(0.0, 0.0, 6.0, 0.0));
    for (int t = 0; t < 10; ++t) world.step(kZeroU);
    EXPECT_GE(world.contacts().link_balloon, 1);
    EXPECT_EQ(world.contacts().base_balloon, 0);
    EXPECT_GT((world.balloon().head<2>() - Vec2(3.6, 3.4)).norm(), 0.05);
  }
}

// ---------------------------------------------------------------------------------------------
// Catch detection

// A calm world with the arm stretched along +x from base b: the end effector is at b + (1, 0).
Scene catch_scene(const Vec2& base, const Vec2& balloon) {
  Scene s = robot_ignores_balloon(calm(paper_scene()));
  s.obstacles.clear();
  s.robot.base = base;
  s.robot.joints = Vec2(0.0, 0.0);
  s.balloon.start = Vec4(balloon.x(), balloon.y(), 0.0, 0.0);
  return s;
}

TEST(WorldCatch, ABalloon029FromTheEndEffectorIsCaughtAtTick0) {
  World world(catch_scene(Vec2(2.0, 3.0), Vec2(3.29, 3.0)), 1);
  EXPECT_NEAR(world.end_effector().x(), 3.0, 1e-12);
  EXPECT_NEAR(world.distance(), 0.29, 1e-6);
  ASSERT_TRUE(world.caught_at().has_value());
  EXPECT_EQ(*world.caught_at(), 0);
  while (!world.done()) world.step(kZeroU);
  EXPECT_EQ(world.tick(), 80);
  EXPECT_EQ(*world.caught_at(), 0);
  EXPECT_NEAR(world.distance(), 0.29, 1e-6);  // epsilon at T
}

TEST(WorldCatch, ABalloon031FromTheEndEffectorIsNotCaught) {
  World world(catch_scene(Vec2(2.0, 3.0), Vec2(3.0, 3.31)), 1);
  EXPECT_NEAR(world.distance(), 0.31, 1e-6);
  EXPECT_FALSE(world.caught_at().has_value());
  while (!world.done()) world.step(kZeroU);
  EXPECT_FALSE(world.caught_at().has_value());
  EXPECT_NEAR(world.distance(), 0.31, 1e-6);
}

TEST(WorldCatch, CaughtAtIsTheFirstTickWithinReachAndEpsilonIsTheLastDistance) {
  // The end effector starts 0.51 m short of the balloon and closes at 0.2 m/s (0.02 m per tick):
  // d(t) = 0.51 - 0.02 t, first <= 0.3 at t = 11; it passes on, so d(T = 50) = |0.51 - 1.0| = 0.49.
  Scene scene = catch_scene(Vec2(1.5, 3.0), Vec2(3.01, 3.0));
  scene.duration = 5.0;
  World world(scene, 1);
  EXPECT_EQ(world.ticks(), 50);
  world.step(Eigen::Vector4d(2.0, 0.0, 0.0, 0.0));
  while (!world.done()) {
    EXPECT_FALSE(world.caught_at().has_value() && world.tick() < 11);
    world.step(kZeroU);
  }
  ASSERT_TRUE(world.caught_at().has_value());
  EXPECT_EQ(*world.caught_at(), 11);
  EXPECT_NEAR(world.distance(), 0.49, 1e-6);
  EXPECT_THROW(world.step(kZeroU), std::logic_error);
}

// ---------------------------------------------------------------------------------------------
// Observation and phi_told

TEST(WorldObservation, NoiseStdIsNoiseTimesBaseBalloonDistance) {
  Scene scene = calm(paper_scene());
  scene.obstacles.clear();
  scene.robot.base = Vec2(1.0, 1.0);
  scene.balloon.start = Vec4(2.2, 2.6, 0.0, 0.0);  // 2.0 m from the base: sigma = 0.2 * 2 = 0.4
  World world(scene, 5);
  EXPECT_NEAR(world.observation_sigma(), 0.4, 1e-6);
  const Vec4 z = world.balloon();
  constexpr int kDraws = 20000;
  Vec4 sum = Vec4::Zero(), sum2 = Vec4::Zero();
  for (int i = 0; i < kDraws; ++i) {
    const Vec4 d = world.observe().o - z;
    sum += d;
    sum2 += d.cwiseProduct(d);
  }
  const Vec4 mean = sum / kDraws;
  for (int k = 0; k < 4; ++k) {
    const double sd = std::sqrt(sum2[k] / kDraws - mean[k] * mean[k]);
    EXPECT_NEAR(sd, 0.4, 0.4 * 0.03) << "component " << k;
    EXPECT_NEAR(mean[k], 0.0, 4.0 * 0.4 / std::sqrt(kDraws)) << "component " << k;
  }
}

TEST(WorldObservation, PhiToldScattersByPhiNoiseTimesPhi) {
  Scene scene = paper_scene();
  scene.wind.phi = -1.5;
  scene.wind.phi_noise = 0.2;  // sd 0.3
  constexpr int kSeeds = 3000;
  double sum = 0.0, sum2 = 0.0;
  for (int s = 0; s < kSeeds; ++s) {
    World world(scene, static_cast<std::uint64_t>(s));
    const double d = world.phi_told() - world.phi_true();
    sum += d;
    sum2 += d * d;
  }
  const double mean = sum / kSeeds, sd = std::sqrt(sum2 / kSeeds - mean * mean);
  EXPECT_NEAR(sd, 0.3, 0.3 * 0.05);
  EXPECT_NEAR(mean, 0.0, 4.0 * 0.3 / std::sqrt(kSeeds));
}

// ---------------------------------------------------------------------------------------------
// Start states

TEST(WorldStart, RandomStartsRespectTheirBoundsAndClearances) {
  const Scene scene = paper_scene();
  constexpr int kSeeds = 2000;
  double sum2 = 0.0;
  for (int s = 0; s < kSeeds; ++s) {
    const Vec4 z = draw_balloon_start(scene, static_cast<std::uint64_t>(s));
    ASSERT_GE(z.x(), 0.5);
    ASSERT_LE(z.x(), 5.5);
    ASSERT_GE(z.y(), 0.5);
    ASSERT_LE(z.y(), 5.5);
    ASSERT_GE((z.head<2>() - scene.robot.base).norm(), 1.0);
    for (const Rect& r : scene.obstacles) ASSERT_GE((z.head<2>() - r.center).norm(), 0.6);
    sum2 += z[2] * z[2] + z[3] * z[3];
  }
  EXPECT_NEAR(std::sqrt(sum2 / (2 * kSeeds)), 0.2, 0.2 * 0.05);
  // The world starts there (in float), and a fixed start is used as is.
  World world(scene, 17);
  const Vec4 z = draw_balloon_start(scene, 17);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(world.balloon()[i], static_cast<double>(static_cast<float>(z[i])));
  Scene fixed = scene;
  fixed.balloon.start = Vec4(1.0, 2.0, 0.3, -0.4);
  EXPECT_EQ(draw_balloon_start(fixed, 17), *fixed.balloon.start);
}

// Regression (found by the clang sanitizer build): x and y were drawn as the two arguments of one
// call, whose evaluation order is unspecified, so g++ and clang gave one seed two starts (x and y
// swapped). The draws are y, x (until the position is clear), then vx, vy.
TEST(WorldStart, TheSameSeedGivesTheSameStartWithAnyCompiler) {
  const Scene scene = paper_scene();
  Rng rng(1, Stream::kStart);
  const double y = rng.uniform(0.5, 5.5);
  const double x = rng.uniform(0.5, 5.5);
  const double vx = rng.normal(0.0, 0.2);
  const double vy = rng.normal(0.0, 0.2);
  // Seed 1's first candidate is clear of the base (1 m) and of every obstacle (0.6 m): it is taken.
  ASSERT_GE((Vec2(x, y) - scene.robot.base).norm(), 1.0);
  for (const Rect& r : scene.obstacles) ASSERT_GE((Vec2(x, y) - r.center).norm(), 0.6);
  EXPECT_EQ(draw_balloon_start(scene, 1), Vec4(x, y, vx, vy));
}

// ---------------------------------------------------------------------------------------------
// Determinism

Eigen::Vector4d command_at(int t) {
  return Eigen::Vector4d(2.5 * std::sin(0.3 * t), 2.5 * std::cos(0.2 * t), 7.0 * std::sin(0.5 * t), -3.0);
}

std::uint64_t run_episode(const Scene& scene, std::uint64_t seed, Vec4* last_observation) {
  World world(scene, seed);
  while (!world.done()) {
    *last_observation = world.observe().o;
    world.step(command_at(world.tick()));
  }
  return world.state_hash();
}

TEST(WorldDeterminism, OneSeedGivesOneHashAnotherSeedAnother) {
  for (const double turbulence : {0.0, 0.8}) {
    Scene scene = paper_scene();
    scene.wind.turbulence = turbulence;
    Vec4 o1, o2, o3;
    const std::uint64_t h1 = run_episode(scene, 42, &o1);
    const std::uint64_t h2 = run_episode(scene, 42, &o2);
    const std::uint64_t h3 = run_episode(scene, 43, &o3);
    EXPECT_EQ(h1, h2) << "turbulence " << turbulence;
    EXPECT_EQ(o1, o2);
    EXPECT_NE(h1, h3);
  }
  // With a fixed start, the seed still changes the turbulence.
  Scene gusty = paper_scene();
  gusty.wind.turbulence = 0.8;
  gusty.balloon.start = Vec4(1.0, 3.0, 0.0, 0.0);
  World a(gusty, 1), b(gusty, 2);
  for (int t = 0; t < 5; ++t) {
    a.step(kZeroU);
    b.step(kZeroU);
  }
  EXPECT_NE(a.balloon(), b.balloon());
}

TEST(WorldDeterminism, StateHashSeesEveryPartOfTheState) {
  const Scene scene = paper_scene();
  World a(scene, 9), b(scene, 9);
  EXPECT_EQ(a.state_hash(), b.state_hash());
  Vec4 z = b.balloon();
  z[3] += 1e-3;
  b.set_balloon(z);
  EXPECT_NE(a.state_hash(), b.state_hash());
  World c(scene, 9);
  Vec8 x = c.robot();
  x[rx::kDTheta2] = 1e-3;
  c.set_robot(x);
  EXPECT_NE(a.state_hash(), c.state_hash());
  a.step(kZeroU);
  World d(scene, 9);
  d.step(kZeroU);
  EXPECT_EQ(a.state_hash(), d.state_hash());
}

// ---------------------------------------------------------------------------------------------
// BalloonOnlyWorld

TEST(BalloonOnlyWorld, ReproducesTheWorldsBalloonBitForBit) {
  const Scene base_scene = robot_ignores_balloon(paper_scene());
  std::vector<Vec4> starts;
  for (std::uint64_t s = 1; s <= 4; ++s) starts.push_back(draw_balloon_start(base_scene, s));
  starts.push_back(Vec4(1.0, 3.0, -3.0, 0.5));   // into the left wall
  starts.push_back(Vec4(1.2, 1.95, 2.5, 0.0));   // into the obstacle at (2, 2)
  BalloonOnlyWorld oracle(base_scene);
  ContactCounts seen;
  for (const Vec4& z0 : starts) {
    Scene scene = base_scene;
    scene.balloon.start = z0;
    World world(scene, 11);
    std::vector<Vec4> truth{world.balloon()};
    while (world.tick() < 80) {
      world.step(command_at(world.tick()));  // the robot moves, and never touches the balloon
      truth.push_back(world.balloon());
    }
    seen += world.contacts();
    for (int k = 0; k <= 80; ++k) {
      const Vec4 r = oracle.rollout(z0, scene.wind.phi, k);
      ASSERT_EQ(r, truth[k]) << "start " << z0.transpose() << ", tick " << k;
    }
  }
  EXPECT_GE(seen.balloon_wall, 1) << "the comparison must cover wall bounces";
  EXPECT_GE(seen.balloon_obstacle, 1) << "the comparison must cover obstacle bounces";
}

TEST(BalloonOnlyWorld, RolloutDependsOnItsArgumentsOnly) {
  BalloonOnlyWorld oracle(paper_scene());
  const Vec4 za(1.2, 1.95, 2.5, 0.0), zb(4.5, 3.0, 0.0, 1.0);
  const Vec4 first = oracle.rollout(za, -1.0, 30);
  oracle.rollout(zb, -1.3, 50);
  EXPECT_EQ(oracle.rollout(za, -1.0, 30), first);
  EXPECT_EQ(oracle.rollout(za, -1.0, 0), Vec4(1.2f, 1.95f, 2.5f, 0.0f));  // float storage
  EXPECT_NE(oracle.rollout(za, -1.1, 30), first);  // phi matters
}

}  // namespace
}  // namespace bc
