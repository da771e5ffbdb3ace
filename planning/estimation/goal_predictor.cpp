#include "planning/estimation/goal_predictor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

namespace bc {

namespace {

// log w_i, up to one constant, of the D-dimensional states state(0..n-1): the density of the target
// N(mean, cov) over that of the Gaussian fitted to the states (the two normalisers are the same for
// every particle). False if either covariance is not positive definite.
template <int D, class State>
bool log_weights(int n, const State& state, const Eigen::Matrix<double, D, 1>& mean,
                 const Eigen::Matrix<double, D, D>& cov, double* out) {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;
  Vec m = Vec::Zero();
  for (int i = 0; i < n; ++i) m += state(i);
  m /= n;
  Mat C = Mat::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec d = state(i) - m;
    C += d * d.transpose();
  }
  C /= (n - 1);
  const Eigen::LLT<Mat> proposal(C);
  const Eigen::LLT<Mat> target(0.5 * (cov + cov.transpose()));
  if (proposal.info() != Eigen::Success || target.info() != Eigen::Success) return false;
  for (int i = 0; i < n; ++i) {
    const Vec s = state(i);
    out[i] = -0.5 * target.matrixL().solve(s - mean).squaredNorm() +
             0.5 * proposal.matrixL().solve(s - m).squaredNorm();
  }
  return true;
}

}  // namespace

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
  if (settings_.reuse_min_ess > 0.0) {
    traj_.resize((static_cast<std::size_t>(kRecordedTicks) + 1) * 4 * n);
    w_.resize(n);
  }
}

void ParticleGoalPredictor::reset(std::uint64_t seed) {
  rng_ = Rng(seed, Stream::kParticles);
  cloud_ticks_ = -1;
  draws_ = reweights_ = 0;
  effective_fraction_ = 1.0;
}

const GoalPrediction& ParticleGoalPredictor::predict_joint(const Vec5& mean, const Mat5& cov,
                                                           int ticks_ahead) {
  const int ticks = std::max(ticks_ahead, 0);
  if (settings_.reuse_min_ess > 0.0 && reweight(mean, cov, ticks)) {
    ++reweights_;
  } else {
    draw(mean, cov, ticks);
    ++draws_;
  }
  return out_;
}

void ParticleGoalPredictor::draw(const Vec5& mean, const Mat5& cov, int ticks) {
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
  if (settings_.reuse_min_ess > 0.0) {
    // The first kRecordedTicks ticks one by one, keeping each tick's states, then the rest in one
    // rollout: the same bits as one rollout (a tick's arithmetic does not depend on how the ticks are
    // batched). Recording every tick instead made ekf-pf's episodes 15 % slower: a chunk then leaves
    // its registers every tick.
    const auto keep = [&](int t) {
      std::copy(x_.begin(), x_.end(), recorded(t, 0));
      std::copy(y_.begin(), y_.end(), recorded(t, 1));
      std::copy(vx_.begin(), vx_.end(), recorded(t, 2));
      std::copy(vy_.begin(), vy_.end(), recorded(t, 3));
    };
    recorded_ticks_ = std::min(ticks, kRecordedTicks);
    keep(0);
    for (int t = 1; t <= recorded_ticks_; ++t) {
      model_.rollout_batch(x_.data(), y_.data(), vx_.data(), vy_.data(), phi_.data(), n, 1);
      keep(t);
    }
    model_.rollout_batch(x_.data(), y_.data(), vx_.data(), vy_.data(), phi_.data(), n, ticks - recorded_ticks_);
    cloud_ticks_ = ticks;
  } else {
    model_.rollout_batch(x_.data(), y_.data(), vx_.data(), vy_.data(), phi_.data(), n, ticks);
  }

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
  effective_fraction_ = 1.0;
}

bool ParticleGoalPredictor::reweight(const Vec5& mean, const Mat5& cov, int ticks) {
  const int n = settings_.num_particles;
  if (cloud_ticks_ < 0 || ticks > cloud_ticks_ || n < 2 || !mean.allFinite() || !cov.allFinite()) return false;
  const int now = cloud_ticks_ - ticks;
  if (now > recorded_ticks_) return false;
  const double sum2 = importance_weights(mean, cov, now);
  const double fraction = 1.0 / (sum2 * n);
  if (!(fraction >= settings_.reuse_min_ess)) return false;  // also a NaN: no weights
  predict_weighted(sum2, ticks);
  effective_fraction_ = fraction;
  return true;
}

double ParticleGoalPredictor::importance_weights(const Vec5& mean, const Mat5& cov, int now) {
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  const int n = settings_.num_particles;
  const double* px = recorded(now, 0);
  const double* py = recorded(now, 1);
  const double* pvx = recorded(now, 2);
  const double* pvy = recorded(now, 3);
  bool ok = false;
  if (cov.row(4).isZero(0.0) && cov.col(4).isZero(0.0)) {
    // phi known: the weights are over z alone, and every particle must carry that phi.
    for (int i = 0; i < n; ++i) {
      if (phi_[i] != mean[4]) return kNone;
    }
    const auto state = [&](int i) { return Vec4(px[i], py[i], pvx[i], pvy[i]); };
    ok = log_weights<4>(n, state, Vec4(mean.head<4>()), Mat4(cov.topLeftCorner<4, 4>()), w_.data());
  } else {
    const auto state = [&](int i) { return (Vec5() << px[i], py[i], pvx[i], pvy[i], phi_[i]).finished(); };
    ok = log_weights<5>(n, state, mean, cov, w_.data());
  }
  if (!ok) return kNone;
  double top = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) top = std::max(top, w_[i]);
  if (!std::isfinite(top)) return kNone;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    w_[i] = std::exp(w_[i] - top);
    sum += w_[i];
  }
  for (int i = 0; i < n; ++i) {
    w_[i] /= sum;
    sum2 += w_[i] * w_[i];
  }
  return sum2;
}

void ParticleGoalPredictor::predict_weighted(double sum2, int ticks) {
  // The draw's rollout left the final states in x_, y_, vx_, vy_.
  const int n = settings_.num_particles;
  Vec4 mz = Vec4::Zero();
  for (int i = 0; i < n; ++i) mz += w_[i] * Vec4(x_[i], y_[i], vx_[i], vy_[i]);
  out_.mean_state = mz;
  out_.mean = mz.head<2>();
  Mat2 c = Mat2::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec2 d = Vec2(x_[i], y_[i]) - out_.mean;
    c += w_[i] * d * d.transpose();
  }
  // Unbiased for weights: equal weights give c / (n - 1).
  out_.cov = sum2 < 1.0 ? Mat2(c / (1.0 - sum2)) : Mat2::Zero();
  // Systematic resampling at the fixed offsets (k + 1/2) / N: no random numbers, so the stream
  // stays as the draws leave it.
  double cum = w_[0];
  int i = 0;
  for (int k = 0; k < n; ++k) {
    const double u = (k + 0.5) / n;
    while (cum < u && i < n - 1) cum += w_[++i];
    out_.points[k] = Vec2(x_[i], y_[i]);
  }
  out_.ticks_ahead = ticks;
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
