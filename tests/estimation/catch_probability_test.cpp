// The catch probability (planning/estimation/catch_probability.hpp) against closed forms and an
// independent numerical integration.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "planning/estimation/catch_probability.hpp"

namespace bc {
namespace {

// P(|m + e| <= r), e ~ N(0, sigma^2 I2), |m| = a, integrated over the disc's chords: for each y in
// [-r, r], the normal mass of x + a over [-sqrt(r^2 - y^2), sqrt(r^2 - y^2)], midpoint rule.
double disc_by_chords(double a, double r, double sigma, int steps = 20000) {
  const double h = 2.0 * r / steps;
  double sum = 0.0;
  for (int i = 0; i < steps; ++i) {
    const double y = -r + (i + 0.5) * h;
    const double half = std::sqrt(r * r - y * y);
    const double py = std::exp(-0.5 * y * y / (sigma * sigma)) / (std::sqrt(2.0 * M_PI) * sigma);
    const double px = 0.5 * (std::erf((half - a) / (std::sqrt(2.0) * sigma)) - std::erf((-half - a) / (std::sqrt(2.0) * sigma)));
    sum += py * px * h;
  }
  return sum;
}

TEST(DiscProbability, AtZeroOffsetItIsTheRayleighDistributionFunction) {
  // 1 - exp(-r^2 / (2 sigma^2)): r = 0.3, sigma = 0.12 gives 1 - exp(-3.125) = 0.956063...
  EXPECT_NEAR(disc_probability(0.0, 0.3, 0.12), 1.0 - std::exp(-3.125), 1e-12);
  EXPECT_NEAR(disc_probability(0.0, 0.3, 0.12), 0.9560631, 1e-7);
}

TEST(DiscProbability, MatchesANumericalIntegrationOverTheDisc) {
  for (const double a : {0.1, 0.25, 0.3, 0.45, 0.8})
    for (const double sigma : {0.05, 0.12, 0.3})
      EXPECT_NEAR(disc_probability(a, 0.3, sigma), disc_by_chords(a, 0.3, sigma), 2e-6) << a << " " << sigma;
  // A circle 25 sigma wide (the normal approximation's range), the offset on its edge: about one half.
  EXPECT_NEAR(disc_probability(0.5, 0.5, 0.02), disc_by_chords(0.5, 0.5, 0.02), 1e-3);
}

TEST(DiscProbability, TheLimitsAreZeroAndOne) {
  EXPECT_EQ(disc_probability(0.2, 0.3, 0.0), 1.0);   // no noise: the indicator
  EXPECT_EQ(disc_probability(0.31, 0.3, 0.0), 0.0);
  EXPECT_EQ(disc_probability(3.0, 0.3, 0.1), 0.0);   // 27 sigma outside
  EXPECT_EQ(disc_probability(0.0, 3.0, 0.1), 1.0);
  EXPECT_TRUE(std::isnan(disc_probability(std::nan(""), 0.3, 0.1)));
}

TEST(CatchProbability, PersistenceAndTerminalSpreadFollowTheirFormulas) {
  const CatchProbability cp;  // follow_time 0.5 s, miss_scale 1
  EXPECT_NEAR(cp.persistence(0.5), std::exp(-1.0), 1e-15);
  EXPECT_EQ(cp.persistence(0.0), 1.0);
  // Far from T the plan's folded arm is no promise: the bound 0.6 m sets sigma_T = 0.2 * 0.6.
  EXPECT_NEAR(cp.terminal_sigma(0.2, 0.3, 0.6, 8.0), 0.12, 1e-6);
  // At T the plan's own extension does; beyond the bound the extension is kept at any time.
  EXPECT_NEAR(cp.terminal_sigma(0.2, 0.3, 0.6, 0.0), 0.06, 1e-15);
  EXPECT_NEAR(cp.terminal_sigma(0.2, 0.9, 0.6, 8.0), 0.18, 1e-15);
  EXPECT_NEAR(cp.terminal_sigma(0.0, 0.9, 0.6, 8.0), 0.01, 1e-15);  // the floor min_sigma
}

TEST(CatchProbability, ParticlesOnThePlannedEndEffectorGiveNearOneAndFarOnesNearZero) {
  CatchProbability cp;
  const Vec2 ee(3.0, 2.0);
  std::vector<Vec2> near, far;
  std::mt19937_64 gen(7);
  std::normal_distribution<double> n(0.0, 0.03);
  for (int i = 0; i < 300; ++i) {
    near.push_back(ee + Vec2(n(gen), n(gen)));
    far.push_back(ee + Vec2(2.0 + n(gen), 1.0 + n(gen)));
  }
  // The last tick (0.1 s left), a sharp terminal miss (sigma_T 0.06 m).
  EXPECT_GT(cp(near, ee, 0.3, 0.1, 0.06), 0.999);
  EXPECT_LT(cp(far, ee, 0.3, 0.1, 0.06), 1e-9);
  // At T exactly: the share of particles within the radius, 1 and 0.
  EXPECT_EQ(cp(near, ee, 0.3, 0.0, 0.06), 1.0);
  EXPECT_EQ(cp(far, ee, 0.3, 0.0, 0.06), 0.0);
  // Far from T the offset is corrected: the cloud 2.2 m away no longer matters, only sigma_T does.
  EXPECT_NEAR(cp(far, ee, 0.3, 8.0, 0.12), 1.0 - std::exp(-3.125), 1e-4);
  // No particles, or a non-finite one: no forecast.
  EXPECT_TRUE(std::isnan(cp({}, ee, 0.3, 1.0, 0.1)));
  std::vector<Vec2> bad = near;
  bad[5].x() = std::nan("");
  EXPECT_TRUE(std::isnan(cp(bad, ee, 0.3, 1.0, 0.1)));
}

TEST(CatchProbability, TwoParticlesAveragedByHand) {
  // s = exp(-0.5 / 0.5) = e^-1; particle 1 on the end effector, particle 2 at 0.5 m, so at s * 0.5 m;
  // sigma = sqrt(1 - s^2) * 0.12. p = (P(0) + P(s * 0.5)) / 2, each from the disc integral.
  CatchProbability cp;
  const double s = std::exp(-1.0), sigma = std::sqrt(1.0 - s * s) * 0.12;
  const double expected = 0.5 * (disc_by_chords(0.0, 0.3, sigma) + disc_by_chords(s * 0.5, 0.3, sigma));
  const Vec2 ee(1.0, 1.0);
  EXPECT_NEAR(cp({ee, ee + Vec2(0.3, 0.4)}, ee, 0.3, 0.5, 0.12), expected, 2e-4);  // the table's interpolation
}

// The table's knots are computed when a particle first needs them: a forecast made after others,
// with another spread, radius and cloud, must use none of their knots. Each forecast of one object
// is compared with that of a fresh object, bit for bit, and the particle on the end effector alone
// with the closed form P(|w| <= r) = 1 - exp(-r^2 / (2 sigma^2)) at offset 0.
TEST(CatchProbability, KnotsOfAnEarlierForecastAreNotReused) {
  CatchProbability reused;
  const Vec2 ee(2.0, 2.0);
  std::mt19937_64 gen(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const double spreads[] = {0.05, 0.3, 0.02, 0.4};
  const double sigmas[] = {0.12, 0.03, 0.2, 0.08};
  const double radii[] = {0.3, 0.5, 0.2, 0.3};
  for (int i = 0; i < 4; ++i) {
    std::vector<Vec2> ps(40);
    for (auto& p : ps) p = ee + spreads[i] * Vec2(n(gen), n(gen));
    CatchProbability fresh;
    const double a = reused(ps, ee, radii[i], 1.0, sigmas[i]);
    EXPECT_EQ(a, fresh(ps, ee, radii[i], 1.0, sigmas[i])) << i;
    const double s = reused.persistence(1.0);
    const double sigma = std::sqrt(1.0 - s * s) * sigmas[i];
    EXPECT_NEAR(reused({ee}, ee, radii[i], 1.0, sigmas[i]),
                1.0 - std::exp(-radii[i] * radii[i] / (2.0 * sigma * sigma)), 1e-12) << i;
  }
}

TEST(CatchProbability, StaysInTheUnitInterval) {
  CatchProbability cp;
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(0.0, 6.0), t(0.0, 8.0), sg(0.0, 0.5);
  std::vector<Vec2> ps(50);
  for (int trial = 0; trial < 200; ++trial) {
    for (auto& p : ps) p = Vec2(u(gen), u(gen));
    const double p = cp(ps, Vec2(u(gen), u(gen)), 0.3, t(gen), sg(gen));
    EXPECT_GE(p, 0.0);
    EXPECT_LE(p, 1.0);
  }
}

}  // namespace
}  // namespace bc

namespace bc {
namespace {

// Offsets and spreads at the edge of the doubles (what the planning-API fuzzer hands a planner):
// a particle whose offset overflows, or whose corrected offset is 0 * inf, counts as no catch, and
// the forecast is the share of the others, never a crash. Found by the kept fuzz_planner corpus
// replayed in the release suite (an index made of a NaN).
TEST(CatchProbability, OverflowingOffsetsAndSpreadsCountAsNoCatch) {
  CatchProbability cp;
  const Vec2 ee(1.0, 1.0);
  const std::vector<Vec2> ps = {ee, Vec2(1.5e308, -1.5e308)};  // the second one's offset overflows
  // 0.1 s left: the offset counts; the far particle cannot be caught, the near one nearly always.
  const double p = cp(ps, ee, 0.3, 0.1, 0.06);
  EXPECT_GT(p, 0.49);
  EXPECT_LE(p, 0.5);
  // A terminal spread of 1e308 m: the chance of the disc, radius^2 / (2 sigma^2), is 0 in doubles.
  EXPECT_EQ(cp(ps, ee, 0.3, 8.0, 1e308), 0.0);
}

}  // namespace
}  // namespace bc
