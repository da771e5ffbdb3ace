// The robot's contact-aware balloon model: free flight against the independent reference
// trajectories, contacts with walls and obstacle boxes against hand-worked numbers, and the batch
// (structure-of-arrays) step against the scalar step bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "engine/scene.hpp"
#include "planning/model/balloon_model.hpp"
#include "planning/model/rng.hpp"
#include "estimation/still_air.hpp"

namespace bc {
namespace {

// No wind and no friction: the balloon flies straight, so contact outcomes can be worked by hand.
BalloonModel ballistic_model(std::vector<Rect> obstacles = {}) {
  WindField f = test::still_air();
  BalloonMap m;
  m.world_size = Vec2(6.0, 6.0);
  m.balloon_radius = 0.125;
  m.restitution = 0.5;
  m.obstacles = std::move(obstacles);
  return BalloonModel(f, m, 0.1);
}

const Rect kBox{Vec2(2.0, 2.0), Vec2(0.4, 0.4)};  // x, y in [1.8, 2.2]

void expect_state(const Vec4& got, const Vec4& want, double tol) {
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(got[k], want[k], tol) << "component " << k << "\n" << got;
}

TEST(BalloonModelContacts, ThrownAtTheLeftWallEndsTouchingItWithHalfItsSpeedBack) {
  // x: 0.2 - 1.0 * 0.1 = 0.1, inside by 0.025: pushed to r = 0.125; vx = -1 becomes -e vx = 0.5;
  // the tangential vy = 0.3 is kept, y = 3.0 + 0.03.
  const BalloonModel g = ballistic_model();
  BalloonContacts c;
  const Vec4 z = g.step(Vec4(0.2, 3.0, -1.0, 0.3), -1.0, &c);
  expect_state(z, Vec4(0.125, 3.03, 0.5, 0.3), 1e-12);
  ASSERT_EQ(c.count, 1);
  EXPECT_NEAR(c.normal[0].x(), 1.0, 1e-15);
  EXPECT_NEAR(c.normal[0].y(), 0.0, 1e-15);
  EXPECT_NEAR(c.normal_speed[0], -1.0, 1e-15);
  EXPECT_NEAR(c.depth[0], 0.025, 1e-12);
}

TEST(BalloonModelContacts, TheTopRightCornerReflectsBothComponents) {
  // (5.8, 5.9) + 0.1 (1.5, 1.0) = (5.95, 6.0): beyond both W - r = 5.875 and H - r = 5.875.
  const BalloonModel g = ballistic_model();
  BalloonContacts c;
  const Vec4 z = g.step(Vec4(5.8, 5.9, 1.5, 1.0), -1.0, &c);
  expect_state(z, Vec4(5.875, 5.875, -0.75, -0.5), 1e-12);
  EXPECT_EQ(c.count, 2);
}

TEST(BalloonModelContacts, ThrownAtABoxFaceEndsOutsideWithReflectedNormalVelocity) {
  // (1.6, 2.05) + 0.1 (1.0, 0.2) = (1.7, 2.07); the closest box point is (1.8, 2.07), 0.1 < r away:
  // pushed to x = 1.8 - 0.125 = 1.675; n = (-1, 0), v_n = -1 -> +0.5 along n: vx = -0.5; vy kept.
  const BalloonModel g = ballistic_model({kBox});
  BalloonContacts c;
  const Vec4 z = g.step(Vec4(1.6, 2.05, 1.0, 0.2), -1.0, &c);
  expect_state(z, Vec4(1.675, 2.07, -0.5, 0.2), 1e-12);
  ASSERT_EQ(c.count, 1);
  EXPECT_NEAR(c.normal[0].x(), -1.0, 1e-15);
  EXPECT_NEAR(c.depth[0], 0.025, 1e-12);
}

TEST(BalloonModelContacts, ABoxCornerPushesOutAlongTheDiagonal) {
  // (2.32, 2.32) + 0.1 (-0.5, -0.5) = (2.27, 2.27); corner (2.2, 2.2) at 0.07 sqrt 2 = 0.0990 < r.
  // n = (1, 1) / sqrt 2; centre to 2.2 + r / sqrt 2 = 2.288388; v_n = -0.5 sqrt 2, reflected to
  // +0.25 sqrt 2 along n: v = (0.25, 0.25).
  const BalloonModel g = ballistic_model({kBox});
  const Vec4 z = g.step(Vec4(2.32, 2.32, -0.5, -0.5), -1.0);
  const double c = 2.2 + 0.125 / std::sqrt(2.0);
  expect_state(z, Vec4(c, c, 0.25, 0.25), 1e-12);
  // Outside the box: exactly touching.
  EXPECT_NEAR(std::hypot(z[0] - 2.2, z[1] - 2.2), 0.125, 1e-12);
}

TEST(BalloonModelContacts, ARecedingBalloonIsPushedOutButKeepsItsVelocity) {
  // (1.72, 2.0) + 0.1 (-0.3, 0.1) = (1.69, 2.01): 0.11 < r from the face x = 1.8, so pushed to
  // 1.675; v_n = +0.3 along n = (-1, 0) is receding, so v is kept.
  const BalloonModel g = ballistic_model({kBox});
  const Vec4 z = g.step(Vec4(1.72, 2.0, -0.3, 0.1), -1.0);
  expect_state(z, Vec4(1.675, 2.01, -0.3, 0.1), 1e-12);
}

TEST(BalloonModelContacts, ACentreInsideTheBoxLeavesThroughTheNearestFace) {
  // (2.1, 2.05) + 0.1 (-0.2, 0) = (2.08, 2.05), inside the box; its faces are 0.28 (left), 0.12
  // (right), 0.25 (bottom), 0.15 (top) away: out through the right one, x = 2.2 + r = 2.325, and
  // vx = -0.2, approaching n = (1, 0), is reflected to 0.1.
  const BalloonModel g = ballistic_model({kBox});
  BalloonContacts c;
  const Vec4 z = g.step(Vec4(2.1, 2.05, -0.2, 0.0), -1.0, &c);
  expect_state(z, Vec4(2.325, 2.05, 0.1, 0.0), 1e-12);
  ASSERT_EQ(c.count, 1);
  EXPECT_NEAR(c.depth[0], 0.12 + 0.125, 1e-12);
}

TEST(BalloonModelContacts, ContactsCanBeSwitchedOff) {
  BalloonModel g = ballistic_model({kBox});
  BalloonMap m = g.map();
  m.collide_walls = false;
  m.collide_obstacles = false;
  const BalloonModel free(g.field(), m, g.dt());
  expect_state(free.step(Vec4(0.2, 3.0, -1.0, 0.3), -1.0), Vec4(0.1, 3.03, -1.0, 0.3), 1e-12);
  expect_state(free.step(Vec4(1.6, 2.05, 1.0, 0.2), -1.0), Vec4(1.7, 2.07, 1.0, 0.2), 1e-12);
}

// The reference trajectories (tests/data), by start index.
std::map<int, std::vector<Vec4>> read_trajectories() {
  std::ifstream in(std::string(BC_TEST_DATA_DIR) + "/balloon-trajectory-reference.csv");
  std::map<int, std::vector<Vec4>> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("start", 0) == 0) continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    if (v.size() == 6) out[static_cast<int>(v[0])].push_back(Vec4(v[2], v[3], v[4], v[5]));
  }
  return out;
}

TEST(BalloonModel, FreeFlightFollowsTheIndependentReferenceTrajectories) {
  const auto traj = read_trajectories();
  ASSERT_EQ(traj.size(), 3u);
  const Scene scene = paper_scene();
  const BalloonModel g(make_wind_field(scene), make_balloon_map(scene), scene.dt);
  for (const auto& [start, states] : traj) {
    ASSERT_GE(states.size(), 81u);
    Vec4 z = states[0];
    double worst = 0.0;
    for (std::size_t t = 1; t < states.size(); ++t) {
      BalloonContacts c;
      z = g.step(z, scene.wind.phi, &c);
      EXPECT_FALSE(c.any()) << "start " << start << " tick " << t;
      worst = std::max(worst, (z - states[t]).cwiseAbs().maxCoeff());
    }
    // Two double-precision implementations differing in the order of a few roundings.
    EXPECT_LT(worst, 1e-9) << "start " << start;
  }
}

TEST(BalloonModel, BatchStepEqualsScalarStepBitwise) {
  const Scene scene = paper_scene();
  // Every batch kernel this CPU runs (the baseline always; AVX2 on most x86-64 machines).
  std::vector<BatchKernel> kernels = {BatchKernel::kBaseline};
  if (batch_kernel_supported(BatchKernel::kAvx2)) kernels.push_back(BatchKernel::kAvx2);
  for (const BatchKernel kernel : kernels)
  for (FrictionLaw law : {FrictionLaw::kPaper, FrictionLaw::kQuadratic}) {
    SCOPED_TRACE("batch kernel " + std::to_string(static_cast<int>(kernel)));
    WindField f = make_wind_field(scene);
    f.friction_law = law;
    BalloonModel g(f, make_balloon_map(scene), scene.dt);
    g.set_batch_kernel(kernel);
    // 37 balloons (two full chunks and a partial one), many of them near walls and boxes.
    constexpr int n = 37;
    double x[n], y[n], vx[n], vy[n], phi[n];
    Rng rng(7);
    std::vector<Vec4> z0(n);
    for (int i = 0; i < n; ++i) {
      // One draw per declarator, in the order g++ evaluated the four arguments of the call this
      // replaces (last first): the order of a call's arguments is unspecified, and clang's differs.
      const double vy0 = rng.normal(0.0, 1.5), vx0 = rng.normal(0.0, 1.5);
      const double y0 = rng.uniform(0.0, 6.0), x0 = rng.uniform(0.0, 6.0);
      z0[i] = Vec4(x0, y0, vx0, vy0);
      x[i] = z0[i][0], y[i] = z0[i][1], vx[i] = z0[i][2], vy[i] = z0[i][3];
      phi[i] = rng.uniform(-1.5, 1.5);
    }
    int contacts = 0;
    std::vector<Vec4> z = z0;
    for (int t = 0; t < 80; ++t) {
      g.step_batch(x, y, vx, vy, phi, n);
      for (int i = 0; i < n; ++i) {
        BalloonContacts c;
        z[i] = g.step(z[i], phi[i], &c);
        contacts += c.count;
        const double b[4] = {x[i], y[i], vx[i], vy[i]};
        ASSERT_EQ(std::memcmp(b, z[i].data(), sizeof b), 0) << "balloon " << i << " tick " << t;
      }
    }
    EXPECT_GT(contacts, 20);  // the contact path was exercised
    // rollout_batch keeps a chunk for all its ticks: the same bits again.
    for (int i = 0; i < n; ++i) x[i] = z0[i][0], y[i] = z0[i][1], vx[i] = z0[i][2], vy[i] = z0[i][3];
    g.rollout_batch(x, y, vx, vy, phi, n, 80);
    for (int i = 0; i < n; ++i) {
      const double b[4] = {x[i], y[i], vx[i], vy[i]};
      ASSERT_EQ(std::memcmp(b, z[i].data(), sizeof b), 0) << "balloon " << i;
    }
  }
}

TEST(BalloonModel, TheWidestSupportedBatchKernelIsChosenAndAnUnsupportedOneRefused) {
  const Scene scene = paper_scene();
  BalloonModel g(make_wind_field(scene), make_balloon_map(scene), scene.dt);
  EXPECT_EQ(g.batch_kernel(), batch_kernel_supported(BatchKernel::kAvx2) ? BatchKernel::kAvx2 : BatchKernel::kBaseline);
  EXPECT_TRUE(batch_kernel_supported(BatchKernel::kBaseline));
  if (!batch_kernel_supported(BatchKernel::kAvx2)) {
    EXPECT_THROW(g.set_batch_kernel(BatchKernel::kAvx2), std::invalid_argument);
  }
  g.set_batch_kernel(BatchKernel::kBaseline);
  EXPECT_EQ(g.batch_kernel(), BatchKernel::kBaseline);
}

TEST(BalloonModel, ABalloonNeverEndsInsideAnObstacleOrOutsideTheWorld) {
  const Scene scene = paper_scene();
  WindField f = make_wind_field(scene);
  f.w_obstacles = 0.5;  // weaker dispersion: frequent contacts
  const BalloonMap m = make_balloon_map(scene);
  const BalloonModel g(f, m, scene.dt);
  Rng rng(11);
  int contacts = 0;
  for (int run = 0; run < 50; ++run) {
    Vec4 z(rng.uniform(0.5, 5.5), rng.uniform(0.5, 5.5), rng.normal(0.0, 1.0), rng.normal(0.0, 1.0));
    for (int t = 0; t < 80; ++t) {
      BalloonContacts c;
      z = g.step(z, -1.0, &c);
      contacts += c.count;
      const double r = m.balloon_radius;
      ASSERT_GE(z[0], r - 1e-12);
      ASSERT_LE(z[0], m.world_size.x() - r + 1e-12);
      ASSERT_GE(z[1], r - 1e-12);
      ASSERT_LE(z[1], m.world_size.y() - r + 1e-12);
      for (const Rect& o : m.obstacles) {
        const double cx = std::clamp(z[0], o.center.x() - 0.5 * o.size.x(), o.center.x() + 0.5 * o.size.x());
        const double cy = std::clamp(z[1], o.center.y() - 0.5 * o.size.y(), o.center.y() + 0.5 * o.size.y());
        ASSERT_GE(std::hypot(z[0] - cx, z[1] - cy), r - 1e-9) << "run " << run << " tick " << t;
      }
    }
  }
  EXPECT_GT(contacts, 10);
}

}  // namespace
}  // namespace bc
