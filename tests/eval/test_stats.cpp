// The statistics of the evaluation against hand-worked and closed-form values.
#include <gtest/gtest.h>

#include <cmath>

#include "app/eval/eval.hpp"
#include "app/eval/result.hpp"
#include "app/eval/runner.hpp"
#include "app/eval/stats.hpp"

namespace bc::eval {
namespace {

constexpr double z = 1.959963984540054;

TEST(Wilson, EightOfTenMatchesTheHandWorkedInterval) {
  const auto [lo, hi] = wilson_interval(8, 10);
  EXPECT_NEAR(lo, 0.490, 5e-4);
  EXPECT_NEAR(hi, 0.943, 5e-4);
}

TEST(Wilson, NoneAndAllOfTenHaveTheClosedFormBounds) {
  // p = 0: [0, z^2 / (n + z^2)]; p = 1: [n / (n + z^2), 1].
  const auto none = wilson_interval(0, 10);
  EXPECT_EQ(none.first, 0.0);
  EXPECT_NEAR(none.second, z * z / (10 + z * z), 1e-12);
  EXPECT_NEAR(none.second, 0.2775, 1e-4);
  const auto all = wilson_interval(10, 10);
  EXPECT_NEAR(all.first, 10 / (10 + z * z), 1e-12);
  EXPECT_EQ(all.second, 1.0);
}

TEST(Wilson, IsSymmetricUnderSwappingSuccessAndFailure) {
  for (int k : {0, 1, 7, 250, 499}) {
    const auto a = wilson_interval(k, 500), b = wilson_interval(500 - k, 500);
    EXPECT_NEAR(a.first, 1.0 - b.second, 1e-12) << k;
    EXPECT_NEAR(a.second, 1.0 - b.first, 1e-12) << k;
  }
}

TEST(Wilson, NoTrialsGiveTheWholeUnitInterval) {
  const auto v = wilson_interval(0, 0);
  EXPECT_EQ(v.first, 0.0);
  EXPECT_EQ(v.second, 1.0);
}

TEST(McNemar, SmallCountsMatchHandWorkedBinomialSums) {
  EXPECT_NEAR(mcnemar_exact_p(0, 5), 2.0 / 32.0, 1e-14);            // 2 C(5,0) / 2^5
  EXPECT_EQ(mcnemar_exact_p(3, 3), 1.0);                            // 2 (1+6+15+20) / 64 > 1
  EXPECT_NEAR(mcnemar_exact_p(1, 9), 2.0 * 11.0 / 1024.0, 1e-14);   // 2 (1 + 10) / 2^10
  EXPECT_NEAR(mcnemar_exact_p(2, 0), 0.5, 1e-14);                   // 2 C(2,0) / 4
  EXPECT_EQ(mcnemar_exact_p(0, 0), 1.0);
}

TEST(McNemar, IsSymmetricInTheDiscordantCounts) {
  EXPECT_EQ(mcnemar_exact_p(10, 20), mcnemar_exact_p(20, 10));
  EXPECT_EQ(mcnemar_exact_p(0, 7), mcnemar_exact_p(7, 0));
}

TEST(McNemar, MatchesExactRationalSumsForLargerCounts) {
  // Reference values summed in exact rational arithmetic (Python fractions, math.comb).
  EXPECT_NEAR(mcnemar_exact_p(10, 20), 0.09873714670538902, 1e-12);
  EXPECT_NEAR(mcnemar_exact_p(40, 60), 0.05688793364098079, 1e-12);
  EXPECT_NEAR(mcnemar_exact_p(450, 550) / 0.0017305360849763176, 1.0, 1e-10);
  EXPECT_NEAR(mcnemar_exact_p(4900, 5100) / 0.04658552770494739, 1.0, 1e-10);
  EXPECT_NEAR(mcnemar_exact_p(3, 40) / 3.0213413992896676e-09, 1.0, 1e-10);
}

TEST(McNemar, StaysFiniteAndNearTheNormalApproximationForAMillionPairs) {
  // Continuity-corrected normal approximation: p ~ erfc((|b - c| - 1) / sqrt(2 (b + c))).
  const int b = 500000, c = 501500;
  const double approx = std::erfc((std::abs(b - c) - 1.0) / std::sqrt(2.0 * (b + c)));
  const double p = mcnemar_exact_p(b, c);
  ASSERT_TRUE(std::isfinite(p));
  EXPECT_NEAR(p, approx, 0.01 * approx);
  // Everything on one side: 2 / 2^n underflows to 0, never NaN.
  EXPECT_EQ(mcnemar_exact_p(0, 5000), 0.0);
}

TEST(Summary, MeanStdMedianAndPercentilesOfHandWorkedLists) {
  const std::vector<double> v = {0.1, 0.2, 0.4, 1.0};
  EXPECT_NEAR(mean(v), 0.425, 1e-15);
  EXPECT_NEAR(stddev(v), std::sqrt(0.4875 / 3.0), 1e-14);
  EXPECT_NEAR(median(v), 0.3, 1e-15);
  EXPECT_NEAR(median({5, 1, 3}), 3.0, 0);
  EXPECT_NEAR(percentile({1, 2, 3, 4, 5}, 0.25), 2.0, 1e-15);
  EXPECT_NEAR(percentile({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.9), 9.0, 1e-12);
  EXPECT_NEAR(percentile({10, 20, 30, 40}, 0.99), 39.7, 1e-12);  // position 2.97: 30 + 0.97 * 10
  EXPECT_TRUE(std::isnan(mean({})));
  EXPECT_TRUE(std::isnan(stddev({1.0})));
  EXPECT_TRUE(std::isnan(median({})));
}

TrialResult trial(int i, double eps, std::optional<int> caught, int base_obstacle, int base_wall,
                  std::optional<double> nees) {
  TrialResult t;
  t.trial = i;
  t.seed = 100 + static_cast<std::uint64_t>(i);
  t.planner = "ekf-pf";
  t.eps = eps;
  t.success = eps <= 0.3;
  t.caught_at = caught;
  t.contacts.base_obstacle = base_obstacle;
  t.contacts.base_wall = base_wall;
  t.contacts.balloon_wall = 7;  // not a base collision: must not count
  t.nees_mean = nees;
  t.observations_rejected = i;
  t.tick_ms_median = i + 1;
  t.tick_ms_p99 = 10.0 * (i + 1);
  t.episode_ms = 100.0 * (i + 1);
  return t;
}

TEST(Aggregate, OfASyntheticListOfFourTrials) {
  const std::vector<TrialResult> ts = {trial(0, 0.1, 5, 1, 0, 4.0), trial(1, 0.2, 10, 0, 2, 6.0),
                                       trial(2, 0.4, std::nullopt, 0, 0, std::nullopt), trial(3, 1.0, 3, 1, 0, 11.0)};
  const PlannerStats s = aggregate("ekf-pf", ts, 0.1);
  EXPECT_EQ(s.episodes, 4);
  EXPECT_EQ(s.successes, 2);
  EXPECT_NEAR(s.success_rate, 0.5, 1e-15);
  const auto w = wilson_interval(2, 4);
  EXPECT_EQ(s.success_ci95.first, w.first);
  EXPECT_EQ(s.success_ci95.second, w.second);
  EXPECT_NEAR(s.eps_mean, 0.425, 1e-15);
  EXPECT_NEAR(s.eps_std, std::sqrt(0.4875 / 3.0), 1e-14);
  EXPECT_NEAR(s.eps_median, 0.3, 1e-15);
  EXPECT_NEAR(s.reach_rate, 0.75, 1e-15);
  EXPECT_NEAR(s.reach_time_median, 0.5, 1e-12);  // median of 0.5, 1.0, 0.3 s
  EXPECT_NEAR(s.collisions_mean, 1.0, 1e-15);    // (1 + 2 + 0 + 1) / 4
  EXPECT_NEAR(s.nees_mean, 7.0, 1e-14);          // the trial without a filter value is left out
  EXPECT_NEAR(s.nees_median, 6.0, 1e-15);
  EXPECT_NEAR(s.rejected_mean, 1.5, 1e-15);
  EXPECT_NEAR(s.tick_ms_median, 2.5, 1e-15);
  EXPECT_NEAR(s.tick_ms_p99, 39.7, 1e-12);
  EXPECT_NEAR(s.episodes_per_second, 4.0, 1e-12);  // 1000 / mean(100, 200, 300, 400) ms
}

TEST(Aggregate, OfNoTrialsIsUndefinedNotZero) {
  const PlannerStats s = aggregate("naive", {}, 0.1);
  EXPECT_EQ(s.episodes, 0);
  EXPECT_TRUE(std::isnan(s.success_rate));
  EXPECT_TRUE(std::isnan(s.eps_mean));
  EXPECT_TRUE(std::isnan(s.nees_mean));
}

TEST(Shards, RoundRobinCoversEveryTrialOnce) {
  std::vector<int> seen(10, 0);
  for (int i = 0; i < 3; ++i)
    for (int t : shard_trials(10, i, 3)) ++seen[static_cast<std::size_t>(t)];
  for (int n : seen) EXPECT_EQ(n, 1);
  EXPECT_EQ(shard_trials(10, 1, 3), (std::vector<int>{1, 4, 7}));
  EXPECT_TRUE(shard_trials(2, 3, 4).empty());
}

TEST(Shards, ParsesIOverNAndRejectsTheRest) {
  int i = -1, n = -1;
  EXPECT_FALSE(parse_shard("2/5", i, n));
  EXPECT_EQ(i, 2);
  EXPECT_EQ(n, 5);
  for (const char* bad : {"5/5", "1", "-1/3", "1/0", "a/3", "1/3/4", "", " 1/3"}) EXPECT_TRUE(parse_shard(bad, i, n)) << bad;
}

TEST(Planners, ListIsCheckedByName) {
  std::vector<std::string> p;
  EXPECT_FALSE(parse_planner_list("naive,ekf-pf", p));
  EXPECT_EQ(p, (std::vector<std::string>{"naive", "ekf-pf"}));
  EXPECT_TRUE(parse_planner_list("naive,bogus", p));
  EXPECT_TRUE(parse_planner_list("naive,naive", p));
  EXPECT_TRUE(parse_planner_list("naive,", p));
  EXPECT_TRUE(parse_planner_list("", p));
}

}  // namespace
}  // namespace bc::eval

namespace bc::eval {
namespace {

// Six forecasts worked by hand:
//   Brier = (0.05^2 + 0.15^2 + 0.85^2 + 0.05^2 + 0.05^2 + 1^2) / 6 = 1.7525 / 6;
//   rate 3/6, so the constant forecast's Brier is 0.25;
//   bins: [0, 0.1) {0.05: miss}: |0.05 - 0| = 0.05; [0.1, 0.2) {0.15 miss, 0.15 catch}: |0.15 - 0.5| =
//   0.35; [0.9, 1] {0.95, 0.95, 1.0 (the last bin holds 1): 2 catches}: |2.9/3 - 2/3| = 0.3;
//   ECE = (1 * 0.05 + 2 * 0.35 + 3 * 0.3) / 6 = 1.65 / 6.
TEST(Calibration, BrierAndEceOfAHandWorkedExample) {
  const Calibration c = calibration(
      {{0.05, false}, {0.15, false}, {0.15, true}, {0.95, true}, {0.95, true}, {1.0, false}});
  EXPECT_EQ(c.n, 6);
  EXPECT_DOUBLE_EQ(c.success_rate, 0.5);
  EXPECT_NEAR(c.brier, 1.7525 / 6.0, 1e-15);
  EXPECT_DOUBLE_EQ(c.brier_constant, 0.25);
  EXPECT_NEAR(c.ece, 1.65 / 6.0, 1e-15);
  EXPECT_EQ(c.bins[0].n, 1);
  EXPECT_EQ(c.bins[1].n, 2);
  EXPECT_EQ(c.bins[9].n, 3);
  EXPECT_NEAR(c.bins[9].p_mean, 2.9 / 3.0, 1e-15);
  EXPECT_NEAR(c.bins[9].success_rate, 2.0 / 3.0, 1e-15);
  for (int k = 2; k < 9; ++k) EXPECT_EQ(c.bins[static_cast<std::size_t>(k)].n, 0) << k;
  EXPECT_TRUE(std::isnan(c.bins[5].p_mean));
}

TEST(Calibration, APerfectForecastScoresZeroAndNoForecastIsUndefined) {
  const Calibration c = calibration({{1.0, true}, {0.0, false}, {1.0, true}});
  EXPECT_EQ(c.brier, 0.0);
  EXPECT_EQ(c.ece, 0.0);
  EXPECT_NEAR(c.brier_constant, 2.0 / 9.0, 1e-15);
  // NaN and values outside [0, 1] are not forecasts: nothing is counted.
  const Calibration none = calibration({{std::nan(""), true}, {1.5, false}, {-0.1, true}});
  EXPECT_EQ(none.n, 0);
  EXPECT_TRUE(std::isnan(none.brier));
  EXPECT_TRUE(std::isnan(none.ece));
}

}  // namespace
}  // namespace bc::eval
