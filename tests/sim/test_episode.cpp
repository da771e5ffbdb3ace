// The episode loop: determinism, records, and the NEES it reports.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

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

std::vector<TickRecord> records(const Scene& scene, const EpisodeOptions& o) {
  std::vector<TickRecord> v;
  run_episode(scene, o, [&](const TickRecord& r) { v.push_back(r); });
  return v;
}

// A what-if under other noise: the past up to tick K exactly, another future after it, and the
// same future for the same draw.
TEST(Episode, RedrawnNoiseKeepsThePastUpToItsTickAndChangesTheFuture) {
  Scene scene = paper_scene();
  scene.wind.turbulence = 0.8;  // gusty.yaml's
  EpisodeOptions o;
  o.planner = "ekf-pf";
  o.seed = 5;
  o.measure_time = false;
  const std::vector<TickRecord> own = records(scene, o);
  constexpr int K = 30;
  o.redraw = NoiseRedraw{K, 1};
  const std::vector<TickRecord> one = records(scene, o), again = records(scene, o);
  o.redraw = NoiseRedraw{K, 2};
  const std::vector<TickRecord> two = records(scene, o);
  ASSERT_EQ(own.size(), 81u);
  ASSERT_EQ(one.size(), 81u);
  for (int t = 0; t <= K; ++t) {
    const auto i = static_cast<std::size_t>(t);
    EXPECT_EQ(one[i].balloon, own[i].balloon) << t;
    EXPECT_EQ(one[i].observation, own[i].observation) << t;
    EXPECT_EQ(one[i].estimate, own[i].estimate) << t;
    EXPECT_EQ(one[i].p_catch, own[i].p_catch) << t;
    EXPECT_EQ(one[i].control, own[i].control) << t;
  }
  // Tick K's kick is the first draw of the new turbulence: the balloon parts at K + 1.
  EXPECT_NE(one[K + 1].balloon, own[K + 1].balloon);
  EXPECT_NE(one[K + 1].observation, own[K + 1].observation);
  EXPECT_NE(two[K + 1].balloon, one[K + 1].balloon);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(again[i].balloon, one[i].balloon) << i;
    EXPECT_EQ(again[i].control, one[i].control) << i;
  }
}

// Without turbulence the balloon's next state depends on its state alone: redrawing at K leaves the
// balloon at K + 1 as it was and changes only what the sensor reports there.
TEST(Episode, RedrawWithoutTurbulenceChangesOnlyTheObservationsAtFirst) {
  EpisodeOptions o;
  o.planner = "ekf";
  o.seed = 9;
  o.measure_time = false;
  const std::vector<TickRecord> own = records(paper_scene(), o);
  constexpr int K = 20;
  o.redraw = NoiseRedraw{K, 3};
  const std::vector<TickRecord> other = records(paper_scene(), o);
  EXPECT_EQ(other[K].control, own[K].control);
  EXPECT_EQ(other[K + 1].balloon, own[K + 1].balloon);
  EXPECT_EQ(other[K + 1].robot, own[K + 1].robot);
  EXPECT_NE(other[K + 1].observation, own[K + 1].observation);
  // The sensor's noise is still 20 % of the distance: the two draws' errors at K + 1 are of that scale.
  const double sigma = 0.2 * (own[K + 1].robot.head<2>() - own[K + 1].balloon.head<2>()).norm();
  const double e_own = (own[K + 1].observation - own[K + 1].balloon).norm();
  const double e_other = (other[K + 1].observation - other[K + 1].balloon).norm();
  EXPECT_LT(e_own, 6.0 * sigma);
  EXPECT_LT(e_other, 6.0 * sigma);
}

TEST(Episode, ARedrawOutsideTheEpisodeIsRefusedNamingItsTicks) {
  EpisodeOptions o;
  o.planner = "naive";
  for (const NoiseRedraw& bad : {NoiseRedraw{80, 1}, NoiseRedraw{-1, 1}, NoiseRedraw{10, 0}}) {
    o.redraw = bad;
    try {
      Episode e(paper_scene(), o);
      ADD_FAILURE() << "accepted tick " << bad.tick << ", draw " << bad.draw;
    } catch (const std::invalid_argument& err) {
      const std::string what = err.what();
      EXPECT_TRUE(what.find("the scene's ticks 0..79") != std::string::npos ||
                  what.find("expected a draw of 1 or more") != std::string::npos)
          << what;
    }
  }
  o.redraw = NoiseRedraw{79, 1};  // the last tick: its kick is the last the world draws
  EXPECT_NO_THROW(run_episode(paper_scene(), o));
}

TEST(Episode, NeesMatchesAHandWorkedValue) {
  // e = (1, 2, 0, 0), Sigma = diag(1, 4, 1, 1): e^T Sigma^-1 e = 1 + 1 = 2.
  Mat4 cov = Mat4::Identity();
  cov(1, 1) = 4.0;
  EXPECT_NEAR(nees(Vec4(1, 2, 0, 0), Vec4::Zero(), cov), 2.0, 1e-14);
}

}  // namespace
}  // namespace bc
