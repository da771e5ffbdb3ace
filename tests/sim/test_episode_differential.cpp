// The episode loop on a differential base: every planner runs the paper scene to T with finite
// commands within the differential limits, the records follow the unicycle step, manual commands
// and set_planner work, episodes are reproducible bit for bit, and ekf-pf catches.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "app/sim/episode.hpp"
#include "engine/scene.hpp"
#include "planning/model/differential_arm.hpp"
#include "planning/planners/registry.hpp"

namespace bc {
namespace {

// paper.yaml with `robot.drive: differential`; a turning limit unlike the forward one, so that a
// command clamped by the wrong axis' limit shows.
Scene differential_paper() {
  Scene s = paper_scene();
  s.name = "paper-differential";
  s.robot.drive = Drive::kDifferential;
  s.robot.heading = 0.0;
  s.robot.max_turn_accel = 5.0;
  return s;
}

EpisodeOptions options(const std::string& planner, std::uint64_t seed) {
  EpisodeOptions o;
  o.planner = planner;
  o.seed = seed;
  o.measure_time = false;
  return o;
}

TEST(DifferentialEpisode, EveryPlannerRunsToTWithFiniteCommandsWithinTheLimits) {
  const Scene scene = differential_paper();
  const DifferentialArm model(scene.robot, scene.dt);
  const Vec4 limit(2.0, 5.0, 6.0, 6.0);  // max_base_accel, max_turn_accel, max_joint_accel twice
  for (const std::string& name : planner_names()) {
    SCOPED_TRACE(name);
    std::vector<TickRecord> records;
    const EpisodeSummary s = run_episode(scene, options(name, 4), [&](const TickRecord& r) { records.push_back(r); });
    ASSERT_EQ(records.size(), 81u);
    EXPECT_EQ(s.ticks, 80);
    double max_turn = 0.0;
    for (std::size_t t = 0; t + 1 < records.size(); ++t) {
      const TickRecord& r = records[t];
      ASSERT_TRUE(r.control.allFinite()) << "tick " << t;
      for (int i = 0; i < 4; ++i) EXPECT_LE(std::abs(r.control[i]), limit[i]) << "tick " << t << " axis " << i;
      max_turn = std::max(max_turn, std::abs(r.control[1]));
      ASSERT_EQ(r.robot.size(), 9);
      // Free of walls and obstacles, the next record is the unicycle step of this one.
      if (s.contacts.base_collisions() == 0) {
        EXPECT_EQ(DifferentialArm::State(records[t + 1].robot), model.step(r.robot, r.control)) << "tick " << t;
      }
      EXPECT_LT((r.ee - model.end_effector(r.robot)).norm(), 1e-12);
    }
    std::printf("%s: epsilon %.3f m, max |alpha| %.2f rad/s^2, base collisions %d\n", name.c_str(), s.epsilon,
                max_turn, s.contacts.base_collisions());
    EXPECT_GT(max_turn, 0.0) << "the base never turned";
    EXPECT_EQ(records.back().control, Vec4::Zero());
  }
}

TEST(DifferentialEpisode, TheSameSeedGivesTheSameEpisodeBitForBit) {
  const Scene scene = differential_paper();
  for (const char* name : {"ekf-pf", "oracle"}) {
    std::vector<TickRecord> a, b, c;
    run_episode(scene, options(name, 21), [&](const TickRecord& r) { a.push_back(r); });
    run_episode(scene, options(name, 21), [&](const TickRecord& r) { b.push_back(r); });
    run_episode(scene, options(name, 22), [&](const TickRecord& r) { c.push_back(r); });
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].robot, b[i].robot) << name << " tick " << i;
      EXPECT_EQ(a[i].control, b[i].control) << name << " tick " << i;
    }
    EXPECT_NE(a.back().robot, c.back().robot) << name;
  }
}

TEST(DifferentialEpisode, ManualCommandsAreClampedToTheDifferentialLimits) {
  const Scene scene = differential_paper();
  Episode episode(scene, options("ekf", 1));
  // Forward 3 -> 2 (max_base_accel), turning -9 -> -5 (max_turn_accel), joints within 6.
  const TickRecord& r = episode.step(Vec4(3.0, -9.0, 1.0, -7.0));
  EXPECT_EQ(r.control, Vec4(2.0, -5.0, 1.0, -6.0));
  EXPECT_EQ(r.mode, "manual");
  const RobotState x = episode.world().robot();
  EXPECT_NEAR(x[dx::kSpeed], 0.2, 1e-15);
  EXPECT_NEAR(x[dx::kTurnRate], -0.5, 1e-15);
  EXPECT_NEAR(x[dx::kHeading], -0.05, 1e-15);
  // The planner still ran for its overlays: the filter has its estimate.
  EXPECT_TRUE(r.has_estimate);
}

TEST(DifferentialEpisode, SetPlannerSwitchesMidEpisodeForBothDrives) {
  for (const Drive drive : {Drive::kHolonomic, Drive::kDifferential}) {
    Scene scene = differential_paper();
    scene.robot.drive = drive;
    Episode episode(scene, options("naive", 3));
    for (int t = 0; t < 10; ++t) episode.step();
    episode.set_planner("oracle");
    const TickRecord& r = episode.step();
    EXPECT_EQ(r.planner, "oracle");
    EXPECT_EQ(r.robot.size(), drive == Drive::kDifferential ? 9 : 8);
    EXPECT_THROW(episode.set_planner("magic"), std::invalid_argument);
    EXPECT_EQ(episode.planner_name(), "oracle");
    while (!episode.done()) episode.step();
    EXPECT_EQ(episode.summary().planner, "oracle");
  }
}

// Measured when this test was written: ekf-pf caught 20 of seeds 1..20 (49 of 1..50). The bar leaves
// room for a few misses.
TEST(DifferentialEpisode, EkfPfCatchesOnMostSeeds) {
  const Scene scene = differential_paper();
  int caught = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) caught += run_episode(scene, options("ekf-pf", seed)).success;
  std::printf("ekf-pf on the differential paper scene: %d of 20 seeds caught\n", caught);
  EXPECT_GE(caught, 16);
}

}  // namespace
}  // namespace bc
