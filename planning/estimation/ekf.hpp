#pragma once
// The extended Kalman filter of the paper (Sec. III, after Thrun, Burgard and Fox, Probabilistic
// Robotics, Table 3.3) over the balloon state z = [x, y, vx, vy], optionally augmented with the wind
// strength phi so that it is learned online. docs/estimation.md gives the equations and choices.
//
// Two layers:
// - ExtendedKalmanFilter<Model>: the numerics, for any model with fixed dimensions (the balloon's
//   in production, a linear one in the tests). Joseph-form update, P symmetrised after every step,
//   LDLT solves (never an inverse), an NIS gate, covariance repair. A model supplies
//     static constexpr int kStateDim, kObsDim;
//     void predict(const State& x, const Cov& P, State& x_next, Cov& F, Cov& Q) const;
//     void measure(const State& x, Obs& h, ObsJac& H, ObsCov& R) const;
//   so the prediction's mean, Jacobian and process noise come from one place (the contact remedy
//   needs all three). An update may also take another measurement model of the same state, one of
//   part of it (fewer rows, still fixed-size).
// - BalloonEkf: the balloon's filter, its settings, its measurement (the whole state or the
//   position alone), initialisation from the first observation and re-initialisation after a run
//   of rejected observations.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "planning/estimation/covariance_repair.hpp"
#include "planning/estimation/robot_contact.hpp"
#include "planning/model/balloon_model.hpp"
#include "planning/model/sensor.hpp"
#include "planning/model/types.hpp"

namespace bc {

// The chi-square bounds of probability 0.999: a consistent filter rejects one good observation in
// a thousand. 4 degrees of freedom for the whole state's observation, 2 for the position alone
// (there the quantile is -2 ln 0.001).
constexpr double kChi2_4dof_999 = 18.4668;
constexpr double kChi2_2dof_999 = 13.8155;

struct KalmanSettings {
  // Reject an observation whose NIS exceeds this; <= 0: no gate. It is the quantile for the
  // measurement's degrees of freedom: the default is a 4-row measurement's.
  double gate_nis = kChi2_4dof_999;
  double eigen_floor = 1e-10;        // covariance repair floors eigenvalues here (state units^2)
};

enum class UpdateOutcome {
  kAccepted,
  kRejectedNonFinite,  // the observation held a NaN or an Inf
  kRejectedGate,       // NIS beyond the gate
  kRejectedSingular,   // the innovation covariance was not positive definite
};

struct UpdateResult {
  UpdateOutcome outcome = UpdateOutcome::kAccepted;
  double nis = 0.0;  // normalised innovation squared nu^T S^-1 nu (0 if not computed)
  bool accepted() const { return outcome == UpdateOutcome::kAccepted; }
};

struct KalmanCounters {
  int predictions = 0;
  int updates = 0;              // observations folded in
  int rejected_nonfinite = 0;
  int rejected_gate = 0;
  int rejected_singular = 0;
  int repairs = 0;              // times P was not positive definite and was repaired
  int rejected() const { return rejected_nonfinite + rejected_gate + rejected_singular; }
};

template <class Model>
class ExtendedKalmanFilter {
 public:
  static constexpr int N = Model::kStateDim;
  static constexpr int M = Model::kObsDim;
  using State = Eigen::Matrix<double, N, 1>;
  using Cov = Eigen::Matrix<double, N, N>;
  using Obs = Eigen::Matrix<double, M, 1>;
  using ObsCov = Eigen::Matrix<double, M, M>;
  using ObsJac = Eigen::Matrix<double, M, N>;

  explicit ExtendedKalmanFilter(const KalmanSettings& settings = KalmanSettings())
      : settings_(settings) {}

  void init(const State& x0, const Cov& P0) {
    x_ = x0;
    P_ = symmetrised<Cov>(P0);
    repair();
  }

  // x <- g(x);  P <- F P F^T + Q.
  void predict(const Model& model) {
    State x_next;
    Cov F, Q;
    model.predict(x_, P_, x_next, F, Q);
    x_ = x_next;
    P_ = symmetrised<Cov>(F * P_ * F.transpose() + Q);
    repair();
    ++counters_.predictions;
  }

  // Folds in the observation o unless it is non-finite or fails the gate; a rejected observation
  // leaves the estimate untouched. `meas` is the Model itself or another measurement model of this
  // state, one that supplies
  //   static constexpr int kObsDim;
  //   void measure(const State& x, Matrix<kObsDim, 1>& h, Matrix<kObsDim, N>& H,
  //                Matrix<kObsDim, kObsDim>& R) const;
  template <class Meas>
  UpdateResult update(const Meas& meas, const Eigen::Matrix<double, Meas::kObsDim, 1>& o) {
    constexpr int D = Meas::kObsDim;
    using MObs = Eigen::Matrix<double, D, 1>;
    using MObsCov = Eigen::Matrix<double, D, D>;
    UpdateResult result;
    if (!o.allFinite()) {
      ++counters_.rejected_nonfinite;
      result.outcome = UpdateOutcome::kRejectedNonFinite;
      return result;
    }
    MObs h;
    Eigen::Matrix<double, D, N> H;
    MObsCov R;
    meas.measure(x_, h, H, R);
    const MObs nu = o - h;
    const Eigen::Matrix<double, D, N> HP = H * P_;
    const MObsCov S = symmetrised<MObsCov>(HP * H.transpose() + R);
    const Eigen::LDLT<MObsCov> ldlt(S);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0.0).all()) {
      ++counters_.rejected_singular;
      result.outcome = UpdateOutcome::kRejectedSingular;
      return result;
    }
    result.nis = nu.dot(ldlt.solve(nu));
    if (!std::isfinite(result.nis) || (settings_.gate_nis > 0.0 && result.nis > settings_.gate_nis)) {
      ++counters_.rejected_gate;
      result.outcome = UpdateOutcome::kRejectedGate;
      return result;
    }
    // K = P H^T S^-1, from the solve S K^T = H P (S and P symmetric).
    const Eigen::Matrix<double, N, D> K = ldlt.solve(HP).transpose();
    x_ += K * nu;
    // Joseph form: symmetric and positive semi-definite for any gain, unlike (I - K H) P.
    const Cov IKH = Cov::Identity() - K * H;
    P_ = symmetrised<Cov>(IKH * P_ * IKH.transpose() + K * R * K.transpose());
    repair();
    ++counters_.updates;
    return result;
  }

  // If P is not symmetric positive definite (an LDLT pivot <= 0), symmetrises it and floors its
  // eigenvalues at settings.eigen_floor. Returns whether it repaired. A non-finite P cannot be
  // repaired: then healthy() turns false and the owner must re-initialise.
  bool repair() {
    if (!P_.allFinite() || !x_.allFinite()) {
      healthy_ = false;
      return false;
    }
    healthy_ = true;
    if (positive_definite(P_)) return false;
    P_ = symmetrised<Cov>(floor_eigenvalues<N>(symmetrised<Cov>(P_), settings_.eigen_floor));
    ++counters_.repairs;
    return true;
  }

  static bool positive_definite(const Cov& P) {
    const Eigen::LDLT<Cov> ldlt(P);
    return ldlt.info() == Eigen::Success && (ldlt.vectorD().array() > 0.0).all();
  }

  const State& x() const { return x_; }
  const Cov& P() const { return P_; }
  bool healthy() const { return healthy_; }
  const KalmanCounters& counters() const { return counters_; }
  const KalmanSettings& settings() const { return settings_; }
  void reset_counters() { counters_ = KalmanCounters(); }
  // Moves the mean (e.g. onto a constraint); P is kept.
  void set_mean(const State& x) { x_ = x; }
  // Test hook: overwrite P without repairing it.
  void set_covariance_unchecked(const Cov& P) { P_ = P; }

 private:
  template <class Mat>
  static Mat symmetrised(const Mat& A) {
    return 0.5 * (A + A.transpose());
  }

  KalmanSettings settings_;
  State x_ = State::Zero();
  Cov P_ = Cov::Identity();
  bool healthy_ = true;
  KalmanCounters counters_;
};

// How the prediction's covariance treats a contact the mean went through (docs/estimation.md).
enum class ContactCovariance {
  kSmooth,     // the smooth step's Jacobian, as if there were no contact
  kPushOut,    // the Jacobian of the contact map itself: projection (I - n n^T) on the position,
               // reflection on the velocity. Collapses the uncertainty along n (the prototype's bug)
  kReflect,    // the smooth Jacobian, then the reflection on the velocity, plus process noise along
               // n for the odds that the true balloon touched where the mean did not, or the
               // reverse (the default)
};

struct EkfSettings {
  bool augment_phi = false;           // learn phi online: state [x, y, vx, vy, phi]
  // Process noise per tick: Q = diag(q_pos, q_pos, q_vel, q_vel) + the turbulence's kick. The
  // engine adds the kick w ~ N(0, k I2), k = turbulence^2 dt, to the velocity before the step, so
  // the step carries w dt into the position as well: per axis k [dt^2, dt; dt, 1] (position, velocity).
  double q_pos = 1e-3;                // m^2
  double q_vel = 1e-2;                // m^2/s^2
  double turbulence = 0.0;            // sigma_w of the scene, m/s per sqrt(s)
  // false: the kick's variance k on the velocities only, Q = diag(q_pos, q_pos, q_vel + k, q_vel + k)
  // (the earlier releases' form, for ablations).
  bool kick_full_covariance = true;
  double q_phi = 1e-8;                // phi's random walk per tick (augmented only); phi is constant
                                      // in an episode, this only keeps its variance from vanishing
  double phi_noise = 0.2;             // the told phi's relative std: phi's prior var (phi_noise phi_told)^2
  // What an observation holds (the scene's observation.measures, handed over by the planner):
  // kState o = z + noise; kPosition o = [x, y, ., .] + noise, its velocity entries ignored
  // whatever they hold (a position-only sensor gives NaN there).
  Measurement measurement = Measurement::kState;
  // R = sigma^2 I (I4, or I2 for kPosition), sigma = max(observation_noise |p_base - p_hat|,
  // sigma_floor), at the estimate.
  double observation_noise = 0.2;     // 1
  double sigma_floor = 1e-3;          // m; keeps R positive definite with the base under the balloon
  double init_velocity_var = 0.0;     // kState: m^2/s^2 added to P0's velocity block (P0 = R(o0) + this)
  // kPosition: the unobserved velocity's prior at (re-)initialisation, N(0, initial_velocity_std^2)
  // per axis (m/s, > 0). 0.5 is the reference prototype's; the engine draws the start velocity
  // N(0, 0.2^2), so on the shipped scenes it is conservative (docs/estimation.md).
  double initial_velocity_std = 0.5;
  // The largest velocity spread per axis the prediction keeps (m/s): the balloon's speeds stay below
  // about 2 m/s in paper.yaml and 5 m/s in gusty.yaml's gusts (the largest over 15 episodes each,
  // naive's runs). Applied to predictions that no update follows (BalloonEkf::bound_spread).
  double max_speed_std = 5.0;
  KalmanSettings kalman;              // kState's gate (4 dof) and the repair floor
  double gate_nis_position = kChi2_2dof_999;  // kPosition's gate (2 dof), in place of kalman.gate_nis;
                                              // <= 0: no gate
  int reinit_after_rejections = 5;    // re-initialise from the observation after this many finite
                                      // observations in a row failed the gate; 0: never
  // The truncated second-order prediction (mean and covariance terms from the Hessian of the wind
  // field, by central differences of its analytic Jacobian): without it the linearisation error of
  // the obstacles' dispersion field, at the early ticks' metre-sized uncertainty, doubles the NEES.
  bool second_order = true;
  double hessian_step = 1e-6;         // the differences' step, m, m/s and 1 for phi
  double second_order_cap = 1.0;      // the covariance term's trace at most this times the first
                                      // order prediction's (and the mean term at one sd)
  ContactCovariance contact = ContactCovariance::kReflect;
  // kReflect: the surfaces within this many position standard deviations of the smooth mean count.
  double contact_range_sigmas = 3.0;
  // kReflect: factors on the added process noise along a contact normal (docs/estimation.md). The
  // position factor was calibrated on model-truth runs of a contact-heavy scene (w_obstacles 0.5).
  double contact_position_inflation = 4.0;
  double contact_velocity_inflation = 1.0;
  // The robot's own bodies as moving walls (robot_contact.hpp), when step() is given them.
  RobotContactSettings robot_contact;
};

// The balloon's process and measurement for the filter core: N = 4 (phi fixed at phi_told) or 5.
template <int N>
struct BalloonProcess {
  static constexpr int kStateDim = N;
  static constexpr int kObsDim = 4;
  using State = Eigen::Matrix<double, N, 1>;
  using Cov = Eigen::Matrix<double, N, N>;

  BalloonModel model;
  EkfSettings settings;
  double phi = -1.0;             // used when N == 4
  Vec2 p_base = Vec2::Zero();    // the robot's base at the observation, for R
  mutable BalloonContacts contacts;  // of the last prediction's mean

  void predict(const State& x, const Cov& P, State& x_next, Cov& F, Cov& Q) const;
  void measure(const State& x, Vec4& h, Eigen::Matrix<double, 4, N>& H, Mat4& R) const;
  // The base process noise (without contact inflation).
  Cov process_noise() const;
  // sigma of the observation noise with the balloon at p.
  double sigma_at(const Vec2& p) const;
};

extern template struct BalloonProcess<4>;
extern template struct BalloonProcess<5>;

// The balloon's position alone (Measurement::kPosition): h(z) = p, H = [I2 0] (phi's column zero
// too), R = sigma^2 I2 with the process's sigma, at the estimate.
template <int N>
struct BalloonPositionMeasurement {
  static constexpr int kObsDim = 2;
  const BalloonProcess<N>& process;  // its settings and base give sigma

  void measure(const Eigen::Matrix<double, N, 1>& x, Vec2& h, Eigen::Matrix<double, 2, N>& H,
               Mat2& R) const;
};

extern template struct BalloonPositionMeasurement<4>;
extern template struct BalloonPositionMeasurement<5>;

struct EkfStats {
  KalmanCounters kalman;   // of the current filter (4- or 5-dim)
  int reinits = 0;         // re-initialisations after a run of rejections or a non-finite P
  int contact_ticks = 0;   // predictions whose mean touched a wall or obstacle
  int robot_contact_ticks = 0;  // predictions whose mean touched the robot's base or links
};

class BalloonEkf {
 public:
  BalloonEkf() = default;
  // Throws std::invalid_argument, naming the field, for kPosition with an initial_velocity_std
  // that is not a positive finite number.
  BalloonEkf(const BalloonModel& model, const EkfSettings& settings);

  // Forgets the estimate; the next observation initialises it. phi starts at phi_told.
  void reset(double phi_told);

  // One tick: predicts to this tick (unless the filter is not initialised yet), then folds in the
  // observation o(t) taken with the base at p_base (for kPosition, o's position alone).
  UpdateResult step(const Vec4& o, const Vec2& p_base);
  // The same, with the robot's bodies at this tick applied to the prediction before the update.
  UpdateResult step(const Vec4& o, const Vec2& p_base, const RobotBodies& bodies);
  // A tick without an observation (the sensor lost the balloon): the same prediction to this tick,
  // its spread bounded (bound_spread), with the robot's bodies, and no update; nothing before the
  // filter is initialised.
  void step_unobserved(const RobotBodies& bodies);
  // The robot-contact remedy on the current (predicted) estimate; returns how many bodies the mean
  // touched.
  int apply_robot_contacts(const RobotBodies& bodies);
  void predict();
  UpdateResult update(const Vec4& o, const Vec2& p_base);

  bool initialized() const { return initialized_; }
  Vec4 z() const;              // z_hat
  Mat4 Sigma() const;          // covariance of z_hat
  double phi() const;          // phi_hat (phi_told if not augmented)
  double phi_var() const;      // its variance (0 if not augmented)
  Vec5 mean5() const;          // [z_hat, phi_hat]
  Mat5 cov5() const;           // joint covariance (phi row and column zero if not augmented)
  bool last_contact() const;   // whether the last prediction's mean touched something
  const EkfSettings& settings() const { return settings_; }
  EkfStats stats() const;

  // Test hooks.
  ExtendedKalmanFilter<BalloonProcess<4>>& filter4() { return f4_; }
  ExtendedKalmanFilter<BalloonProcess<5>>& filter5() { return f5_; }

 private:
  // After a prediction that no update followed: the position variances capped at the world's, the
  // velocity ones at max_speed_std (ekf.cpp).
  void bound_unupdated();
  template <class Filter>
  void bound_spread(Filter& filter);
  void initialize(const Vec4& o, const Vec2& p_base);
  // Whether the measured part of o is finite.
  bool measured_finite(const Vec4& o) const;
  // The core filter's update with the measurement model of settings.measurement.
  UpdateResult fold_in(const Vec4& o);

  EkfSettings settings_;
  BalloonProcess<4> p4_;
  BalloonProcess<5> p5_;
  ExtendedKalmanFilter<BalloonProcess<4>> f4_;
  ExtendedKalmanFilter<BalloonProcess<5>> f5_;
  bool initialized_ = false;
  bool ever_initialized_ = false;
  int rejected_in_a_row_ = 0;
  int reinits_ = 0;
  int contact_ticks_ = 0;
  int robot_contact_ticks_ = 0;
  double phi_told_ = -1.0;
};

}  // namespace bc
