// The episode loop: determinism, records, and the NEES it reports.
#include <gtest/gtest.h>

#include <cmath>

#include "app/sim/episode.hpp"
#include "engine/scene.hpp"

namespace bc {
namespace {

TEST(Episode, SameSeedGivesTheSameEpisodeBitForBit) {
  const Scene scene = paper_scene();
  EpisodeOptions o;
  o.planner = "ekf-pf";
  o.seed = 11;
  o.measure_time = false;
  std::vector<TickRecord> a, b;
  run_episode(scene, o, [&](const TickRecord& r) { a.push_back(r); });
  run_episode(scene, o, [&](const TickRecord& r) { b.push_back(r); });
  ASSERT_EQ(a.size(), 81u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].balloon, b[i].balloon);
    EXPECT_EQ(a[i].robot, b[i].robot);
    EXPECT_EQ(a[i].control, b[i].control);
    EXPECT_EQ(a[i].estimate, b[i].estimate);
  }
  o.seed = 12;
  std::vector<TickRecord> c;
  run_episode(scene, o, [&](const TickRecord& r) { c.push_back(r); });
  EXPECT_NE(a.back().balloon, c.back().balloon);
}

TEST(Episode, RecordsEveryTickAndTheFinalState) {
  EpisodeOptions o;
  o.planner = "naive";
  int expected_tick = 0;
  const EpisodeSummary s = run_episode(paper_scene(), o, [&](const TickRecord& r) {
    EXPECT_EQ(r.tick, expected_tick++);
    EXPECT_NEAR(r.t, r.tick * 0.1, 1e-12);
    EXPECT_NEAR(r.distance, (r.ee - r.balloon.head<2>()).norm(), 1e-12);
  });
  EXPECT_EQ(expected_tick, 81);
  EXPECT_EQ(s.success, s.epsilon <= 0.3);
  EXPECT_FALSE(s.nees_mean.has_value());  // naive has no filter
}

TEST(Episode, NeesMatchesAHandWorkedValue) {
  // e = (1, 2, 0, 0), Sigma = diag(1, 4, 1, 1): e^T Sigma^-1 e = 1 + 1 = 2.
  Mat4 cov = Mat4::Identity();
  cov(1, 1) = 4.0;
  EXPECT_NEAR(nees(Vec4(1, 2, 0, 0), Vec4::Zero(), cov), 2.0, 1e-14);
}

}  // namespace
}  // namespace bc
