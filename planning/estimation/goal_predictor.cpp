#include "planning/estimation/goal_predictor.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace bc {

const GoalPrediction& GoalPredictor::predict(const Vec4& z_hat, const Mat4& Sigma, double phi,
                                             double phi_var, int ticks_ahead) {
  Vec5 mean;
  mean << z_hat, phi;
  Mat5 cov = Mat5::Zero();
  cov.topLeftCorner<4, 4>() = Sigma;
  cov(4, 4) = phi_var;
  return predict_joint(mean, cov, ticks_ahead);
}

Mat5 covariance_sqrt(const Mat5& cov) {
  if (!cov.allFinite()) return Mat5::Zero();
  // LDLT with pivoting copes with the semi-definite case (a zero phi variance, a zero covariance),
  // which Cholesky (LLT) does not: cov = P^T L D L^T P, so S = P^T L D^(1/2).
  const Eigen::LDLT<Mat5> ldlt(0.5 * (cov + cov.transpose()));
  const Vec5 sqrt_d = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt();
  const Mat5 L = ldlt.matrixL();
  const Mat5 LD = L * sqrt_d.asDiagonal();
  Mat5 S = ldlt.transpositionsP().transpose() * LD;
  return S;
}

ParticleGoalPredictor::ParticleGoalPredictor(const BalloonModel& model,
                                             const ParticleSettings& settings, std::uint64_t seed)
    : model_(model), settings_(settings), rng_(seed, Stream::kParticles) {
  settings_.num_particles = std::max(settings_.num_particles, 1);
  const std::size_t n = static_cast<std::size_t>(settings_.num_particles);
  x_.resize(n);
  y_.resize(n);
  vx_.resize(n);
  vy_.resize(n);
  phi_.resize(n);
  out_.points.resize(n);
}

void ParticleGoalPredictor::reset(std::uint64_t seed) { rng_ = Rng(seed, Stream::kParticles); }

const GoalPrediction& ParticleGoalPredictor::predict_joint(const Vec5& mean, const Mat5& cov,
                                                           int ticks_ahead) {
  const int n = settings_.num_particles;
  const Mat5 S = covariance_sqrt(cov);
  // Five normals per particle whatever the covariance, so that the stream advances the same way on
  // every call.
  for (int i = 0; i < n; ++i) {
    Vec5 xi;
    for (int k = 0; k < 5; ++k) xi[k] = rng_.normal();
    const Vec5 s = mean + S * xi;
    x_[i] = s[0];
    y_[i] = s[1];
    vx_[i] = s[2];
    vy_[i] = s[3];
    phi_[i] = s[4];
  }
  const int ticks = std::max(ticks_ahead, 0);
  model_.rollout_batch(x_.data(), y_.data(), vx_.data(), vy_.data(), phi_.data(), n, ticks);

  Vec4 sum = Vec4::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec4 z(x_[i], y_[i], vx_[i], vy_[i]);
    sum += z;
    out_.points[i] = z.head<2>();
  }
  out_.mean_state = sum / n;
  out_.mean = out_.mean_state.head<2>();
  Mat2 c = Mat2::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec2 d = out_.points[i] - out_.mean;
    c += d * d.transpose();
  }
  out_.cov = n > 1 ? Mat2(c / (n - 1)) : Mat2::Zero();
  out_.ticks_ahead = ticks;
  return out_;
}

SigmaPointGoalPredictor::SigmaPointGoalPredictor(const BalloonModel& model,
                                                 const SigmaPointSettings& settings)
    : model_(model), settings_(settings) {
  out_.points.resize(kPoints);
}

const GoalPrediction& SigmaPointGoalPredictor::predict_joint(const Vec5& mean, const Mat5& cov,
                                                             int ticks_ahead) {
  constexpr double n = kDim;
  const double a2 = settings_.alpha * settings_.alpha;
  const double lambda = a2 * (n + settings_.kappa) - n;
  const double w0m = lambda / (n + lambda);
  const double w0c = w0m + (1.0 - a2 + settings_.beta);
  const double wi = 1.0 / (2.0 * (n + lambda));
  const Mat5 S = std::sqrt(n + lambda) * covariance_sqrt(cov);

  auto put = [&](int i, const Vec5& s) {
    x_[i] = s[0];
    y_[i] = s[1];
    vx_[i] = s[2];
    vy_[i] = s[3];
    phi_[i] = s[4];
  };
  put(0, mean);
  for (int k = 0; k < kDim; ++k) {
    put(1 + k, mean + S.col(k));
    put(1 + kDim + k, mean - S.col(k));
  }
  const int ticks = std::max(ticks_ahead, 0);
  model_.rollout_batch(x_, y_, vx_, vy_, phi_, kPoints, ticks);

  Vec4 m = Vec4::Zero();
  for (int i = 0; i < kPoints; ++i) {
    const Vec4 z(x_[i], y_[i], vx_[i], vy_[i]);
    m += (i == 0 ? w0m : wi) * z;
    out_.points[i] = z.head<2>();
  }
  out_.mean_state = m;
  out_.mean = m.head<2>();
  Mat2 c = Mat2::Zero();
  for (int i = 0; i < kPoints; ++i) {
    const Vec2 d = out_.points[i] - out_.mean;
    c += (i == 0 ? w0c : wi) * d * d.transpose();
  }
  out_.cov = c;
  out_.ticks_ahead = ticks;
  return out_;
}

}  // namespace bc
