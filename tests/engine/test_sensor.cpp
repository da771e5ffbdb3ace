// A sensor that can lose the balloon (observation.dropout, observation.occlusion): the line of sight
// on hand-worked segments (crossing, touching, clear), dropout's rate against its probability
// within a binomial bound, the observation stream drawn as documented with the losses off and the
// same draws with them on (nothing else of the episode changes), occlusion in the world, and random
// starts clear of obstacles larger than the paper's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/calm_scene.hpp"
#include "engine/line_of_sight.hpp"
#include "engine/scene.hpp"
#include "engine/world.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

const Eigen::Vector4d kZeroU = Eigen::Vector4d::Zero();

using test::calm;

// A command that moves the robot about, the same whatever the world observes (open loop).
Eigen::Vector4d command_at(int t) {
  return Eigen::Vector4d(1.5 * std::sin(0.3 * t), 1.5 * std::cos(0.2 * t), 4.0 * std::sin(0.5 * t), -2.0);
}

// ---------------------------------------------------------------------------------------------
// Line of sight. The square [1.5, 2.5]^2: every coordinate below is exact in binary, so "touching"
// is exactly touching.

const Rect kSquare{Vec2(2.0, 2.0), Vec2(1.0, 1.0)};

void expect_crossing(const Vec2& a, const Vec2& b, bool crosses) {
  EXPECT_EQ(segment_crosses_rect(a, b, kSquare), crosses) << a.transpose() << " -> " << b.transpose();
  // Either way along the segment.
  EXPECT_EQ(segment_crosses_rect(b, a, kSquare), crosses) << b.transpose() << " -> " << a.transpose();
}

TEST(LineOfSight, ASegmentThroughTheInsideCrosses) {
  expect_crossing(Vec2(0.5, 0.5), Vec2(3.5, 3.5), true);    // the diagonal, through the centre
  expect_crossing(Vec2(1.0, 2.25), Vec2(3.0, 2.25), true);  // a horizontal chord a quarter from the top
  expect_crossing(Vec2(2.0, 0.5), Vec2(2.0, 3.5), true);    // vertical: dx = 0 with x inside
  // The corner region: y = x - 0.75 enters through the bottom at x = 2.25 and leaves through the
  // right side at y = 1.75.
  expect_crossing(Vec2(1.75, 1.0), Vec2(3.25, 2.5), true);
  // Ending inside (a balloon cannot be inside an obstacle; the geometry still says crossing).
  expect_crossing(Vec2(0.5, 2.0), Vec2(1.75, 2.0), true);
}

TEST(LineOfSight, ASegmentThatOnlyTouchesTheBorderDoesNotCross) {
  expect_crossing(Vec2(1.0, 2.5), Vec2(3.0, 2.5), false);  // along the top edge
  expect_crossing(Vec2(1.5, 0.5), Vec2(1.5, 3.5), false);  // along the left edge
  // y = x - 1 meets the square at its corner (2.5, 1.5) alone.
  expect_crossing(Vec2(2.0, 1.0), Vec2(3.0, 2.0), false);
  // y = x + 1 meets the opposite corner (1.5, 2.5) alone.
  expect_crossing(Vec2(1.0, 2.0), Vec2(2.0, 3.0), false);
  // Ending on the left face.
  expect_crossing(Vec2(0.5, 2.0), Vec2(1.5, 2.0), false);
}

TEST(LineOfSight, ASegmentThatPassesByOrStopsShortIsClear) {
  expect_crossing(Vec2(0.5, 0.5), Vec2(1.0, 3.0), false);   // left of the square
  expect_crossing(Vec2(0.5, 2.0), Vec2(1.25, 2.0), false);  // stops 0.25 m short
  expect_crossing(Vec2(3.0, 0.5), Vec2(3.0, 3.5), false);   // vertical, right of it
  // The line y = x - 1.25 passes below the corner (2.5, 1.5) by 0.25 / sqrt(2).
  expect_crossing(Vec2(2.0, 0.75), Vec2(3.0, 1.75), false);
  // A point (a zero-length segment) outside.
  expect_crossing(Vec2(1.0, 1.0), Vec2(1.0, 1.0), false);
}

TEST(LineOfSight, AnyObstacleOnTheWayBlocksTheSight) {
  const std::vector<Rect> obstacles = {Rect{Vec2(4.0, 1.0), Vec2(0.5, 0.5)}, kSquare};
  EXPECT_TRUE(sight_blocked(Vec2(0.5, 0.5), Vec2(3.5, 3.5), obstacles));   // the square
  EXPECT_TRUE(sight_blocked(Vec2(0.5, 1.0), Vec2(5.0, 1.0), obstacles));   // the small one
  EXPECT_FALSE(sight_blocked(Vec2(0.5, 0.5), Vec2(5.0, 0.5), obstacles));  // under both
  EXPECT_FALSE(sight_blocked(Vec2(0.5, 0.5), Vec2(3.5, 3.5), {}));
}

// ---------------------------------------------------------------------------------------------
// Dropout

// The ticks 1..T-1 of one long episode (the robot braking, the balloon in the paper's wind): how
// many observations were lost, all of them to dropout, NaN throughout.
int dropped_ticks(double p, int ticks, std::uint64_t seed) {
  Scene scene = paper_scene();
  scene.duration = ticks * scene.dt;
  scene.observation_dropout = p;
  World world(scene, seed);
  int lost = 0;
  while (!world.done()) {
    const Observation o = world.observe();
    if (world.tick() == 0) {
      EXPECT_TRUE(o.observed()) << "tick 0 is always observed";
    } else if (!o.observed()) {
      ++lost;
      EXPECT_EQ(o.lost, ObservationLoss::kDropout);
      EXPECT_TRUE(o.o.array().isNaN().all()) << "tick " << world.tick();
    } else {
      EXPECT_TRUE(o.o.allFinite());
    }
    world.step(kZeroU);
  }
  return lost;
}

TEST(WorldDropout, TheRateOfLostTicksIsTheDropoutProbabilityWithinABinomialBound) {
  constexpr int kTicks = 10000;  // 9999 ticks that can be lost
  const int n = kTicks - 1;
  for (const double p : {0.05, 0.3, 0.7}) {
    const int k = dropped_ticks(p, kTicks, 3);
    // k ~ Binomial(n, p): 4.5 standard deviations either way (a false failure in 1.5e5 runs).
    const double sd = std::sqrt(n * p * (1.0 - p));
    EXPECT_NEAR(k, n * p, 4.5 * sd) << "p " << p << ": " << k << " of " << n;
  }
  EXPECT_EQ(dropped_ticks(0.0, 2000, 3), 0);
  EXPECT_EQ(dropped_ticks(1.0, 2000, 3), 1999);
}

// With the losses off, observe() draws the observation stream as documented: o = z + sigma N(0, 1)
// per component, four normals per call, nothing else; which is what it drew before the sensor could
// lose the balloon.
TEST(WorldDropout, WithDropoutZeroEveryObservationIsTheNoiseStreamsDrawOnTheTruth) {
  Scene scene = paper_scene();
  scene.wind.turbulence = 0.8;
  ASSERT_EQ(scene.observation_dropout, 0.0);
  ASSERT_FALSE(scene.observation_occlusion);
  World world(scene, 17);
  Rng noise(17, Stream::kObservation);
  while (!world.done()) {
    const Vec4 z = world.balloon();
    const double sigma = scene.observation_noise * (world.robot().head<2>() - z.head<2>()).norm();
    Vec4 expected;
    for (int i = 0; i < 4; ++i) expected[i] = z[i] + sigma * noise.normal();
    const Observation o = world.observe();
    ASSERT_TRUE(o.observed());
    ASSERT_EQ(o.o, expected) << "tick " << world.tick();
    world.step(command_at(world.tick()));
  }
}

// Dropout and occlusion change which ticks observe and nothing else: the same start, the same gusts
// (the state after every tick, bit for bit, under the same commands) and the same noise on every
// tick that does observe.
TEST(WorldDropout, LosingObservationsChangesNothingElseAboutTheEpisode) {
  Scene plain = paper_scene();
  plain.wind.turbulence = 0.8;
  Scene losing = plain;
  losing.observation_dropout = 0.5;
  losing.observation_occlusion = true;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    World a(plain, seed), b(losing, seed);
    int lost = 0;
    ASSERT_EQ(a.balloon(), b.balloon()) << "the start";
    while (!a.done()) {
      const Observation oa = a.observe(), ob = b.observe();
      ASSERT_TRUE(oa.observed());
      if (ob.observed()) {
        ASSERT_EQ(oa.o, ob.o) << "seed " << seed << " tick " << a.tick();
      } else {
        ++lost;
      }
      a.step(command_at(a.tick()));
      b.step(command_at(b.tick()));
      ASSERT_EQ(a.state_hash(), b.state_hash()) << "seed " << seed << " tick " << a.tick();
    }
    EXPECT_GT(lost, 20) << "seed " << seed;  // about half of 79
  }
}

// ---------------------------------------------------------------------------------------------
// Occlusion

// The paper's base at (0.5, 0.5), one 1 m square at (2, 2), no wind and a robot that stays: the
// balloon at rest stays hidden, or seen, for the whole episode.
Scene behind_a_square(const Vec4& balloon) {
  Scene s = calm(paper_scene());
  s.obstacles = {kSquare};
  s.balloon.start = balloon;
  s.duration = 2.0;
  s.observation_occlusion = true;
  return s;
}

TEST(WorldOcclusion, AnObstacleBetweenBaseAndBalloonHidesItFromTickOneOn) {
  // (3.5, 3.5): the segment from (0.5, 0.5) runs through the square's centre.
  World hidden(behind_a_square(Vec4(3.5, 3.5, 0.0, 0.0)), 1);
  // (3.5, 1.0): the segment y = 0.5 + x / 6 stays below the square (y <= 1.08 < 1.5).
  World seen(behind_a_square(Vec4(3.5, 1.0, 0.0, 0.0)), 1);
  while (!hidden.done()) {
    const Observation h = hidden.observe(), s = seen.observe();
    EXPECT_TRUE(s.observed()) << "tick " << seen.tick();
    if (hidden.tick() == 0) {
      EXPECT_TRUE(h.observed()) << "tick 0 is always observed";
    } else {
      EXPECT_EQ(h.lost, ObservationLoss::kOcclusion) << "tick " << hidden.tick();
      EXPECT_TRUE(h.o.array().isNaN().all());
    }
    hidden.step(kZeroU);
    seen.step(kZeroU);
  }
}

TEST(WorldOcclusion, OcclusionIsReportedBeforeDropout) {
  Scene hidden = behind_a_square(Vec4(3.5, 3.5, 0.0, 0.0));
  hidden.observation_dropout = 1.0;
  Scene seen = behind_a_square(Vec4(3.5, 1.0, 0.0, 0.0));
  seen.observation_dropout = 1.0;
  World h(hidden, 1), s(seen, 1);
  h.observe();
  s.observe();
  h.step(kZeroU);
  s.step(kZeroU);
  EXPECT_EQ(h.observe().lost, ObservationLoss::kOcclusion);
  EXPECT_EQ(s.observe().lost, ObservationLoss::kDropout);
  // Without occlusion the hidden balloon is seen.
  hidden.observation_occlusion = false;
  hidden.observation_dropout = 0.0;
  World open(hidden, 1);
  open.observe();
  open.step(kZeroU);
  EXPECT_TRUE(open.observe().observed());
}

// ---------------------------------------------------------------------------------------------
// Random starts among large obstacles

// occluded.yaml's 0.8 m squares reach 0.57 m from their centres along the diagonals: a start 0.6 m
// from a centre alone could put the balloon (radius 0.125 m) over a corner: 1.6 % of the starts that
// rule allows, some 45 of these 3000 seeds' without the check.
TEST(WorldStart, ARandomStartNeverOverlapsAnObstacleLargerThanThePapers) {
  Scene scene = paper_scene();
  for (Rect& r : scene.obstacles) r.size = Vec2(0.8, 0.8);
  for (std::uint64_t seed = 1; seed <= 3000; ++seed) {
    const Vec2 p = draw_balloon_start(scene, seed).head<2>();
    for (const Rect& r : scene.obstacles) {
      const Vec2 d = ((p - r.center).cwiseAbs() - 0.5 * r.size).cwiseMax(0.0);
      ASSERT_GE(d.norm(), scene.balloon.radius) << "seed " << seed;
    }
  }
}

}  // namespace
}  // namespace bc
