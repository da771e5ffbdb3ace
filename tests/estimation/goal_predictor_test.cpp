// The goal predictors: a zero covariance reproduces the deterministic rollout bit for bit; the
// particle mean converges like 1 / sqrt(N) against a large-N reference; a seed fixes the particles;
// the particles are drawn with the belief's covariance; the sigma points match the particle mean for
// a small covariance.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstring>
#include <vector>

#include "engine/scene.hpp"
#include "planning/estimation/goal_predictor.hpp"
#include "estimation/still_air.hpp"

namespace bc {
namespace {

BalloonModel paper_model() {
  const Scene s = paper_scene();
  return BalloonModel(make_wind_field(s), make_balloon_map(s), s.dt);
}

const Vec4 kZ(1.2, 3.1, 0.3, -0.4);  // left of the centre, clear of the boxes

Mat4 belief_cov(double pos_sd, double vel_sd) {
  Mat4 S = Mat4::Zero();
  S.diagonal() << pos_sd * pos_sd, pos_sd * pos_sd, vel_sd * vel_sd, vel_sd * vel_sd;
  S(0, 2) = S(2, 0) = 0.3 * pos_sd * vel_sd;  // some correlation
  return S;
}

bool same_bits(const Vec2& a, const Vec2& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 2) == 0; }

TEST(CovarianceSqrt, IsASquareRootAlsoWhenSemiDefinite) {
  Mat5 A;
  A << 4, 1, 0.5, 0, 0.2,  //
      1, 3, 0.1, 0.2, 0,   //
      0.5, 0.1, 2, 0.3, 0, //
      0, 0.2, 0.3, 1, 0.1, //
      0.2, 0, 0, 0.1, 0.5;
  const Mat5 S = covariance_sqrt(A);
  EXPECT_LE((S * S.transpose() - A).cwiseAbs().maxCoeff(), 1e-12);
  // Rank 2 (a zero phi variance and a degenerate block).
  Eigen::Matrix<double, 5, 2> B;
  B << 1, 0, 2, 1, 0, 1, 1, 1, 0, 0;
  const Mat5 C = B * B.transpose();
  const Mat5 T = covariance_sqrt(C);
  EXPECT_LE((T * T.transpose() - C).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(covariance_sqrt(Mat5::Zero()).isZero(0.0));
}

TEST(ParticleGoalPredictor, ZeroCovarianceReproducesTheDeterministicRolloutBitwise) {
  const BalloonModel g = paper_model();
  for (int ticks : {0, 1, 37, 80}) {
    const Vec2 want = g.rollout(kZ, -1.1, ticks).head<2>();
    ParticleGoalPredictor pf(g, ParticleSettings{300}, 7);
    const GoalPrediction& p = pf.predict(kZ, Mat4::Zero(), -1.1, 0.0, ticks);
    ASSERT_EQ(p.points.size(), 300u);
    for (const Vec2& q : p.points) ASSERT_TRUE(same_bits(q, want)) << "ticks " << ticks;
    EXPECT_LE((p.mean - want).norm(), 1e-12);
    EXPECT_LE(p.cov.norm(), 1e-20);
    SigmaPointGoalPredictor up(g);
    const GoalPrediction& u = up.predict(kZ, Mat4::Zero(), -1.1, 0.0, ticks);
    for (const Vec2& q : u.points) ASSERT_TRUE(same_bits(q, want)) << "ticks " << ticks;
  }
}

TEST(ParticleGoalPredictor, AFixedSeedGivesTheSameParticles) {
  const BalloonModel g = paper_model();
  const Mat4 S = belief_cov(0.2, 0.2);
  ParticleGoalPredictor a(g, ParticleSettings{300}, 42), b(g, ParticleSettings{300}, 42),
      c(g, ParticleSettings{300}, 43);
  const std::vector<Vec2> pa = a.predict(kZ, S, -1.0, 0.01, 40).points;
  const std::vector<Vec2> pb = b.predict(kZ, S, -1.0, 0.01, 40).points;
  const std::vector<Vec2> pc = c.predict(kZ, S, -1.0, 0.01, 40).points;
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) ASSERT_TRUE(same_bits(pa[i], pb[i])) << i;
  int differ = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) differ += same_bits(pa[i], pc[i]) ? 0 : 1;
  EXPECT_EQ(differ, 300);
  // Successive calls continue the stream; reset(seed) restarts it.
  const std::vector<Vec2> second = a.predict(kZ, S, -1.0, 0.01, 40).points;
  EXPECT_FALSE(same_bits(second[0], pa[0]));
  a.reset(42);
  const GoalPrediction& again = a.predict(kZ, S, -1.0, 0.01, 40);
  for (std::size_t i = 0; i < pa.size(); ++i) ASSERT_TRUE(same_bits(again.points[i], pa[i])) << i;
  // No reallocation after the first call: the buffer handed out stays where it was.
  const Vec2* data = again.points.data();
  EXPECT_EQ(a.predict(kZ, S, -1.0, 0.01, 40).points.data(), data);
}

TEST(ParticleGoalPredictor, ParticlesAreDrawnWithTheBeliefsCovariance) {
  // ticks_ahead 0: the final positions are the draws themselves; their sample covariance must match
  // Sigma's position block within the sampling error (sd of a variance estimate ~ sqrt(2/N) s^2).
  const BalloonModel g = paper_model();
  const int n = 20000;
  ParticleGoalPredictor pf(g, ParticleSettings{n}, 3);
  Mat4 S = belief_cov(0.3, 0.5);
  S(0, 1) = S(1, 0) = 0.02;
  const GoalPrediction& p = pf.predict(kZ, S, -1.0, 0.0, 0);
  const double tol = 5.0 * std::sqrt(2.0 / n) * 0.09;
  EXPECT_NEAR(p.cov(0, 0), 0.09, tol);
  EXPECT_NEAR(p.cov(1, 1), 0.09, tol);
  EXPECT_NEAR(p.cov(0, 1), 0.02, tol);
  EXPECT_NEAR(p.mean.x(), kZ.x(), 5.0 * 0.3 / std::sqrt(n));
  EXPECT_NEAR(p.mean.y(), kZ.y(), 5.0 * 0.3 / std::sqrt(n));
}

TEST(ParticleGoalPredictor, TheMeanConvergesLikeOneOverRootN) {
  const BalloonModel g = paper_model();
  const Mat4 S = belief_cov(0.15, 0.15);
  const int ticks = 30;
  ParticleGoalPredictor ref(g, ParticleSettings{400000}, 999);
  const GoalPrediction& r = ref.predict(kZ, S, -1.0, 0.0025, ticks);
  const Vec2 truth = r.mean;
  const double spread = std::sqrt(r.cov.trace());  // the predicted goal's spread, m
  ASSERT_GT(spread, 0.05);
  // RMS error of the N-particle mean over 40 seeds; the central limit theorem says
  // sqrt(tr(cov) / N) (the reference's own error, spread / sqrt(400000), is negligible).
  std::vector<double> rms;
  for (int n : {50, 200, 800, 3200}) {
    double sum2 = 0.0;
    for (int seed = 0; seed < 40; ++seed) {
      ParticleGoalPredictor pf(g, ParticleSettings{n}, 100 + seed);
      sum2 += (pf.predict(kZ, S, -1.0, 0.0025, ticks).mean - truth).squaredNorm();
    }
    const double e = std::sqrt(sum2 / 40);
    const double clt = spread / std::sqrt(static_cast<double>(n));
    EXPECT_GT(e, 0.6 * clt) << "N = " << n;
    EXPECT_LT(e, 1.5 * clt) << "N = " << n;
    rms.push_back(e);
  }
  // 64 times the particles, an eighth of the error.
  EXPECT_GT(rms.front() / rms.back(), 5.0);
  EXPECT_LT(rms.front() / rms.back(), 13.0);
}

TEST(SigmaPointGoalPredictor, MatchesTheParticleMeanForASmallCovariance) {
  // Against 100 000 particles: within their own error plus 2 % of the spread, and closer than the
  // single rollout of the mean (which misses the second-order bias the sigma points capture).
  const BalloonModel g = paper_model();
  struct Case {
    double sd;
    int ticks;
  };
  for (const Case c : {Case{0.03, 10}, Case{0.03, 20}, Case{0.01, 40}}) {
    const Mat4 S = belief_cov(c.sd, c.sd);
    const double phi_var = 0.4 * c.sd * c.sd;
    ParticleGoalPredictor pf(g, ParticleSettings{100000}, 5);
    const GoalPrediction& p = pf.predict(kZ, S, -1.0, phi_var, c.ticks);
    SigmaPointGoalPredictor up(g);
    const GoalPrediction& u = up.predict(kZ, S, -1.0, phi_var, c.ticks);
    ASSERT_EQ(u.points.size(), 11u);
    const double spread = std::sqrt(p.cov.trace());
    const double mc = 4.0 * spread / std::sqrt(100000.0);
    const double err = (u.mean - p.mean).norm();
    EXPECT_LT(err, mc + 0.02 * spread) << "sd " << c.sd << " ticks " << c.ticks;
    EXPECT_LT(err, 0.5 * (g.rollout(kZ, -1.0, c.ticks).head<2>() - p.mean).norm())
        << "sd " << c.sd << " ticks " << c.ticks;
    // The covariance too, to 10 %.
    EXPECT_NEAR(u.cov.trace(), p.cov.trace(), 0.1 * p.cov.trace()) << "ticks " << c.ticks;
  }
}

TEST(SigmaPointGoalPredictor, OnALinearModelTheMeanAndCovarianceAreExact) {
  // No field, no friction, no contacts in reach: p(T) = p + T dt v exactly, so the unscented mean
  // and covariance are the closed form mean and A Sigma A^T.
  WindField f = test::still_air();
  BalloonMap m;
  m.collide_walls = false;
  const BalloonModel g(f, m, 0.1);
  const Mat4 S = belief_cov(0.2, 0.1);
  SigmaPointGoalPredictor up(g);
  const GoalPrediction& u = up.predict(kZ, S, -1.0, 0.0, 20);
  const double T = 20 * 0.1;
  Eigen::Matrix<double, 2, 4> A;
  A << 1, 0, T, 0, 0, 1, 0, T;
  EXPECT_LE((u.mean - A * kZ).norm(), 1e-12);
  EXPECT_LE((u.cov - A * S * A.transpose()).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace bc
