// The goal predictors: a zero covariance reproduces the deterministic rollout bit for bit; the
// particle mean converges like 1 / sqrt(N) against a large-N reference; a seed fixes the particles;
// the particles are drawn with the belief's covariance; the sigma points match the particle mean for
// a small covariance; a re-weighted cloud predicts the new belief's closed form in still air, and a
// cloud that cannot be re-weighted is drawn anew with the same bits as without reuse.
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

// Still air, no walls: p(T) = p + T dt v, so a belief's prediction has a closed form.
BalloonModel linear_model() {
  BalloonMap m;
  m.collide_walls = false;
  return BalloonModel(test::still_air(), m, 0.1);
}

Mat5 joint(const Mat4& S, double phi_var) {
  Mat5 C = Mat5::Zero();
  C.topLeftCorner<4, 4>() = S;
  C(4, 4) = phi_var;
  return C;
}

TEST(ParticleGoalPredictor, AReweightedCloudPredictsTheNewBeliefsClosedForm) {
  const BalloonModel g = linear_model();
  const int n = 4000;
  Mat4 F = Mat4::Identity();  // one tick: p += dt v
  F(0, 2) = F(1, 3) = 0.1;
  for (double phi_var : {0.0, 0.01}) {  // phi known (weights over z) and uncertain (over [z, phi])
    ParticleGoalPredictor pf(g, ParticleSettings{n, 0.1}, 11);
    const Mat4 S0 = belief_cov(0.2, 0.1);
    Vec5 m0;
    m0 << kZ, -1.0;
    const Vec2 stale = pf.predict_joint(m0, joint(S0, phi_var), 40).mean;
    // The next tick's belief, as an update would leave it: moved and narrower.
    Vec5 m1;
    m1 << F * kZ + Vec4(0.05, -0.04, 0.03, 0.02), -1.0;
    const Mat4 S1 = 0.7 * F * S0 * F.transpose();
    const GoalPrediction& p = pf.predict_joint(m1, joint(S1, phi_var), 39);
    EXPECT_EQ(pf.draws(), 1);
    ASSERT_EQ(pf.reweights(), 1) << "phi_var " << phi_var;
    Eigen::Matrix<double, 2, 4> A;
    A << 1, 0, 3.9, 0, 0, 1, 0, 3.9;
    const Vec2 want = A * m1.head<4>();
    const Mat2 want_cov = A * S1 * A.transpose();
    const double se = std::sqrt(want_cov.trace() / (pf.effective_fraction() * n));
    EXPECT_GT(pf.effective_fraction(), 0.1);
    EXPECT_LT(pf.effective_fraction(), 0.9);
    EXPECT_LT((p.mean - want).norm(), 4.0 * se) << "phi_var " << phi_var;
    // The stale cloud is far off, so the weights did the work.
    EXPECT_GT((stale - want).norm(), 10.0 * se);
    EXPECT_NEAR(p.cov.trace(), want_cov.trace(), 0.15 * want_cov.trace());
    // The resampled points carry the same mean.
    Vec2 points_mean = Vec2::Zero();
    for (const Vec2& q : p.points) points_mean += q / n;
    EXPECT_LT((points_mean - p.mean).norm(), 2.0 * se);
  }
}

TEST(ParticleGoalPredictor, ACloudThatCannotBeReweightedIsDrawnAnew) {
  const BalloonModel g = linear_model();
  const Mat4 S = belief_cov(0.2, 0.1);
  ParticleGoalPredictor pf(g, ParticleSettings{300, 0.1}, 5);
  pf.predict(kZ, S, -1.0, 0.0, 40);
  // Two metres off: no particle is near the new belief.
  pf.predict(kZ + Vec4(2.0, 0.0, 0.0, 0.0), S, -1.0, 0.0, 39);
  EXPECT_EQ(pf.draws(), 2);
  // More ticks ahead than the cloud has left: another final tick.
  pf.predict(kZ, S, -1.0, 0.0, 45);
  EXPECT_EQ(pf.draws(), 3);
  // A phi other than the particles' own, with phi known.
  pf.predict(kZ, S, -0.5, 0.0, 44);
  EXPECT_EQ(pf.draws(), 4);
  // A semi-definite belief.
  pf.predict(kZ, Mat4::Zero(), -0.5, 0.0, 43);
  EXPECT_EQ(pf.draws(), 5);
  EXPECT_EQ(pf.reweights(), 0);
  // Nine ticks on, past the ticks a draw records.
  pf.predict(kZ, S, -0.5, 0.0, 30);
  pf.predict(kZ, S, -0.5, 0.0, 21);
  EXPECT_EQ(pf.draws(), 7);
}

TEST(ParticleGoalPredictor, DrawingAnewWithReuseOnGivesTheBitsOfNoReuse) {
  // A threshold of 1 refuses every unequal weighting, so each call draws: the draws, rolled out tick
  // by tick for the recording, must equal the one-piece rollout of a predictor without reuse.
  const BalloonModel g = paper_model();
  const Mat4 S = belief_cov(0.2, 0.2);
  ParticleGoalPredictor with(g, ParticleSettings{300, 1.0}, 9), without(g, ParticleSettings{300, 0.0}, 9);
  for (int ticks : {60, 59, 58, 3, 2}) {
    const Vec4 z = kZ + Vec4(0.001 * ticks, 0.0, 0.0, 0.0);
    const GoalPrediction& a = with.predict(z, S, -1.0, 0.01, ticks);
    const GoalPrediction& b = without.predict(z, S, -1.0, 0.01, ticks);
    for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_TRUE(same_bits(a.points[i], b.points[i])) << ticks;
    EXPECT_TRUE(same_bits(a.mean, b.mean));
  }
  EXPECT_EQ(with.draws(), 5);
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
