#pragma once
// Goal prediction (paper Sec. III): the belief N(z_hat, Sigma) of the balloon now, pushed through the
// robot's contact-aware balloon model g to the final tick T, gives the goal z_hat(T) ~ PF(z | g,
// z_hat, Sigma, T). Two predictors behind one interface:
// - ParticleGoalPredictor: the paper's forward particle filter. N particles (default 300) drawn from
//   the belief (phi too, when its variance is given), rolled out in structure-of-arrays batches.
// - SigmaPointGoalPredictor: the unscented transform's 2n + 1 sigma points (n = 5 with phi), for
//   speed; exact for the mean to second order of g.
// Both return the mean and covariance of the final positions and the final positions themselves
// (for drawing). Neither allocates after construction; the returned reference stays valid until the
// next call.
#include <cstdint>
#include <string>
#include <vector>

#include "planning/model/balloon_model.hpp"
#include "planning/model/rng.hpp"
#include "planning/model/types.hpp"

namespace bc {

struct GoalPrediction {
  Vec2 mean = Vec2::Zero();       // of the final positions, m
  Mat2 cov = Mat2::Zero();        // their covariance, m^2
  Vec4 mean_state = Vec4::Zero(); // of the final states [x, y, vx, vy]
  std::vector<Vec2> points;       // the final positions of the particles or sigma points
  int ticks_ahead = 0;
};

class GoalPredictor {
 public:
  virtual ~GoalPredictor() = default;
  virtual std::string name() const = 0;
  // Restarts the predictor's random stream (Stream::kParticles of seed).
  virtual void reset(std::uint64_t seed) = 0;
  // The prediction `ticks_ahead` ticks ahead from the joint belief N(mean, cov) over [z, phi].
  virtual const GoalPrediction& predict_joint(const Vec5& mean, const Mat5& cov, int ticks_ahead) = 0;

  // From the belief N(z_hat, Sigma) and phi ~ N(phi, phi_var) independent of z
  // (phi_var = 0: phi known).
  const GoalPrediction& predict(const Vec4& z_hat, const Mat4& Sigma, double phi, double phi_var,
                                int ticks_ahead);
};

// A square root S of a symmetric positive semi-definite cov, S S^T = cov, from its LDLT factor
// (pivots below zero, from rounding, count as zero). A non-finite cov gives S = 0.
Mat5 covariance_sqrt(const Mat5& cov);

struct ParticleSettings {
  int num_particles = 300;  // N
  // Re-weighting instead of re-rolling; 0 (the default) disables. When > 0, a call that aims at the
  // same final tick as the cloud drawn at an earlier call (ticks_ahead no more than the cloud has
  // left, as a shrinking horizon's successive calls do) keeps that cloud and re-weights it to the new
  // belief, while the weights' effective sample size stays at least this fraction of N; below it the
  // cloud is drawn and rolled out anew. See ParticleGoalPredictor.
  double reuse_min_ess = 0.0;
};

// With reuse (ParticleSettings::reuse_min_ess > 0) each draw records the particles' states at its
// first ticks. A later call j ticks on takes the particles' states there, s_i, and weighs them by
// N(s_i; mean, cov) / q(s_i), the new belief over the density they have, q being the Gaussian fitted
// to them (over [z, phi], or z alone when phi is known): importance sampling of the new belief with
// the old cloud as proposal. The prediction is then the weighted mean and covariance of the
// particles' final states, and `points` their systematic resampling by weight (N points, each
// standing for 1 / N of the mass). Either covariance not positive definite, or too small an
// effective sample size, draws anew.
class ParticleGoalPredictor : public GoalPredictor {
 public:
  explicit ParticleGoalPredictor(const BalloonModel& model, const ParticleSettings& settings = {},
                        std::uint64_t seed = 0);
  std::string name() const override { return "particles"; }
  void reset(std::uint64_t seed) override;
  const GoalPrediction& predict_joint(const Vec5& mean, const Mat5& cov, int ticks_ahead) override;
  int num_particles() const { return settings_.num_particles; }
  // Of the calls since construction or reset: how many drew a cloud, and how many re-weighted one.
  int draws() const { return draws_; }
  int reweights() const { return reweights_; }
  // The last prediction's effective sample size as a fraction of N (1 for a fresh draw).
  double effective_fraction() const { return effective_fraction_; }

 private:
  void draw(const Vec5& mean, const Mat5& cov, int ticks);
  // The re-weighted last cloud as the prediction, if it may be (the class comment).
  bool reweight(const Vec5& mean, const Mat5& cov, int ticks);
  // Fills w_ with the normalised weights of the cloud's particles `now` ticks after their draw;
  // returns their sum of squares (1 / the effective sample size), NaN if there are none.
  double importance_weights(const Vec5& mean, const Mat5& cov, int now);
  // out_ from the weights and the cloud's final states.
  void predict_weighted(double sum2, int ticks);
  double* recorded(int tick, int component) {
    return traj_.data() + (static_cast<std::size_t>(tick) * 4 + component) * settings_.num_particles;
  }

  BalloonModel model_;
  ParticleSettings settings_;
  Rng rng_;
  // Structure of arrays, one entry per particle.
  std::vector<double> x_, y_, vx_, vy_, phi_;
  // Reuse: the states of the last draw at its first ticks, [tick][x, y, vx, vy][particle] for ticks
  // 0..recorded_ticks_, its ticks ahead (-1: none), and the weights. A cloud is re-weighted at most
  // kRecordedTicks ticks after its draw (in the paper's scene the effective sample size falls below
  // a third within 1-5 ticks).
  static constexpr int kRecordedTicks = 8;
  std::vector<double> traj_, w_;
  int cloud_ticks_ = -1, recorded_ticks_ = 0;
  int draws_ = 0, reweights_ = 0;
  double effective_fraction_ = 1.0;
  GoalPrediction out_;
};

// Scaled unscented transform (Julier 2002; Wan and van der Merwe 2000). Defaults give the
// symmetric set: the centre point has weight 0 and the 2n others 1 / (2n).
struct SigmaPointSettings {
  double alpha = 1.0;  // spread of the points about the mean
  double beta = 0.0;   // prior knowledge of the distribution's kurtosis (2 is optimal for a Gaussian
                       // in the covariance, but makes the centre's covariance weight 2 with alpha 1)
  double kappa = 0.0;  // secondary scaling
};

class SigmaPointGoalPredictor : public GoalPredictor {
 public:
  static constexpr int kDim = 5;                 // n: [x, y, vx, vy, phi]
  static constexpr int kPoints = 2 * kDim + 1;   // 2n + 1

  explicit SigmaPointGoalPredictor(const BalloonModel& model, const SigmaPointSettings& settings = {});
  std::string name() const override { return "sigma-points"; }
  void reset(std::uint64_t) override {}  // deterministic
  const GoalPrediction& predict_joint(const Vec5& mean, const Mat5& cov, int ticks_ahead) override;

 private:
  BalloonModel model_;
  SigmaPointSettings settings_;
  double x_[kPoints], y_[kPoints], vx_[kPoints], vy_[kPoints], phi_[kPoints];
  GoalPrediction out_;
};

}  // namespace bc
