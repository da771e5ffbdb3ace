#include "planning/estimation/ekf.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "internal/gaussian.hpp"

namespace bc {
namespace {

// Hessians of a_k (k = 0, 1) with respect to the state [z] or [z, phi], by central differences of
// the analytic Jacobian (a is linear in phi, so its phi column is exact), under the model's field
// dispersed from its map's obstacles.
template <int N>
std::array<Eigen::Matrix<double, N, N>, 2> accel_hessians(const BalloonModel& model, const Vec4& z,
                                                          double phi, double h) {
  using Mat = Eigen::Matrix<double, N, N>;
  using Jac = Eigen::Matrix<double, 2, N>;
  auto jac = [&](const Vec4& zz, double pp) {
    const WindJacobian J = wind_accel_jacobian(model.field(), model.map().obstacles, pp, zz);
    Jac out;
    out.template leftCols<4>() = J.dz;
    if constexpr (N == 5) out.col(4) = J.dphi;
    return out;
  };
  std::array<Mat, 2> H;
  for (int j = 0; j < N; ++j) {
    Vec4 dz = Vec4::Zero();
    double dphi = 0.0;
    (j < 4 ? dz[j] : dphi) = h;
    const Jac D = (jac(z + dz, phi + dphi) - jac(z - dz, phi - dphi)) / (2.0 * h);
    H[0].col(j) = D.row(0).transpose();
    H[1].col(j) = D.row(1).transpose();
  }
  for (Mat& m : H) m = Mat(0.5 * (m + m.transpose()));
  return H;
}

}  // namespace

template <int N>
typename BalloonProcess<N>::Cov BalloonProcess<N>::process_noise() const {
  const double dt = model.dt();
  const double k = settings.turbulence * settings.turbulence * dt;  // the kick's variance per axis
  Cov Q = Cov::Zero();
  for (int axis = 0; axis < 2; ++axis) {
    const int p = axis, v = 2 + axis;
    Q(p, p) = settings.q_pos;
    Q(v, v) = settings.q_vel + k;
    if (settings.kick_full_covariance) {
      Q(p, p) += k * dt * dt;
      Q(p, v) = Q(v, p) = k * dt;
    }
  }
  if constexpr (N == 5) Q(4, 4) = settings.q_phi;
  return Q;
}

template <int N>
double BalloonProcess<N>::sigma_at(const Vec2& p) const {
  return std::max(settings.observation_noise * (p_base - p).norm(), settings.sigma_floor);
}

template <int N>
void BalloonProcess<N>::predict(const State& x, const Cov& P, State& x_next, Cov& F, Cov& Q) const {
  const Vec4 z = x.template head<4>();
  double ph = phi;
  if constexpr (N == 5) ph = x[4];
  const double dt = model.dt();
  const double e = model.map().restitution;

  const BalloonStepJacobian J = model.jacobian(z, ph);
  F.setIdentity();
  F.template topLeftCorner<4, 4>() = J.dz;
  if constexpr (N == 5) F.template block<4, 1>(0, 4) = J.dphi;
  Q = process_noise();

  // The smooth step, with the second-order terms of the truncated second-order filter: for
  // z' = f(x), E[z'_i] += 1/2 tr(H_i P) and Cov[z'_i, z'_j] += 1/2 tr(H_i P H_j P), H_i the Hessian
  // of z'_i. Here z' = [p + dt^2 a + ..., v + dt a], so H_i is dt^2 or dt times the Hessian of a.
  Vec4 zs = model.step_smooth(z, ph);
  if (settings.second_order) {
    const auto Ha = accel_hessians<N>(model, z, ph, settings.hessian_step);
    const double scale[4] = {dt * dt, dt * dt, dt, dt};
    const int axis[4] = {0, 1, 0, 1};
    const Cov HP[2] = {Ha[0] * P, Ha[1] * P};
    Vec4 b;
    Mat4 C;
    for (int i = 0; i < 4; ++i) {
      b[i] = 0.5 * scale[i] * HP[axis[i]].trace();
      for (int j = 0; j <= i; ++j) {
        C(i, j) = 0.5 * scale[i] * scale[j] * (HP[axis[i]] * HP[axis[j]]).trace();
        C(j, i) = C(i, j);
      }
    }
    // The expansion only holds while the spread is small against the field's curvature; with a
    // large P (after rejected observations) or across the softening floor's kink it would feed on
    // itself (C grows like P^2). So the terms are capped against the first-order prediction: C at
    // second_order_cap times its trace, each b_i at one of its standard deviations.
    const Mat4 P1 = (F * P * F.transpose() + Q).template topLeftCorner<4, 4>();
    const double tr1 = P1.trace(), trC = C.trace();
    if (!(trC <= settings.second_order_cap * tr1)) {
      C *= trC > 0.0 ? settings.second_order_cap * tr1 / trC : 0.0;
    }
    for (int i = 0; i < 4; ++i) {
      const double sd = std::sqrt(std::max(P1(i, i), 0.0));
      b[i] = std::clamp(std::isfinite(b[i]) ? b[i] : 0.0, -sd, sd);
    }
    if (C.allFinite()) Q.template topLeftCorner<4, 4>() += C;
    zs += b;
  }
  // The mean goes through the contact-aware model.
  Vec4 zn = zs;
  model.resolve_contacts(zn, &contacts);
  x_next.template head<4>() = zn;
  if constexpr (N == 5) x_next[4] = x[4];
  if (settings.contact == ContactCovariance::kSmooth) return;

  // The smooth prediction's covariance, for the odds of a contact.
  const Cov P_smooth = F * P * F.transpose() + Q;
  for (int k = 0; k < contacts.count; ++k) {
    const Vec2 n = contacts.normal[k];
    const Mat2 nnT = n * n.transpose();
    Cov C = Cov::Identity();
    if (contacts.normal_speed[k] < 0.0) C.template block<2, 2>(2, 2) = Mat2::Identity() - (1.0 + e) * nnT;
    if (settings.contact == ContactCovariance::kPushOut) {
      C.template block<2, 2>(0, 0) = Mat2::Identity() - nnT;
    }
    F = C * F;
  }
  if (settings.contact != ContactCovariance::kReflect) return;

  // kReflect: the truth, spread about the smooth prediction, may touch a surface the mean did not,
  // or miss one the mean touched. For each surface within contact_range_sigmas of the smooth mean,
  // c its clearance and sigma_n the spread along its normal n:
  // - the mean touched (c < 0): the truth missed with probability q = 1 - Phi(-c / sigma_n); then
  //   it differs by the push-out |c| in position and by the reflection in normal velocity;
  // - the mean missed (c >= 0): the truth crossed the surface during this tick with probability
  //   q = Phi(-c / sigma_n) - Phi(-c_now / sigma_now) (mass already beyond it now is the Gaussian's,
  //   not the world's); then it differs by the reflection.
  // The reflection changes v_n by (1 + e) v_n where v_n < 0: its second moment is
  // (1 + e)^2 E[min(v_n, 0)^2] with v_n ~ N(n.v_s, n^T P_vv n). Each is added to Q along n n^T, times
  // the inflation factors.
  const double sig = std::sqrt(P_smooth.template topLeftCorner<2, 2>().trace());
  BalloonSurface surf[8];
  const int ns = model.surfaces_near(zs.template head<2>(), settings.contact_range_sigmas * sig, surf, 8);
  for (int k = 0; k < ns; ++k) {
    const Vec2 n = surf[k].normal;
    const Mat2 nnT = n * n.transpose();
    const double c = surf[k].clearance;
    const double var_n = n.dot(P_smooth.template topLeftCorner<2, 2>() * n);
    const double p = var_n > 0.0 ? normal_cdf(-c / std::sqrt(var_n)) : (c < 0.0 ? 1.0 : 0.0);
    double q;
    if (c < 0.0) {
      q = 1.0 - p;
      Q.template block<2, 2>(0, 0) += q * settings.contact_position_inflation * c * c * nnT;
    } else {
      const BalloonSurface now = model.surface(surf[k].id, z.template head<2>());
      const double var_now = now.normal.dot(P.template topLeftCorner<2, 2>() * now.normal);
      const double p_now = var_now > 0.0 ? normal_cdf(-now.clearance / std::sqrt(var_now))
                                          : (now.clearance < 0.0 ? 1.0 : 0.0);
      q = std::max(p - p_now, 0.0);
    }
    const double vn = zs.template tail<2>().dot(n);
    const double var_vn = n.dot(P_smooth.template block<2, 2>(2, 2) * n);
    Q.template block<2, 2>(2, 2) += q * settings.contact_velocity_inflation * (1.0 + e) * (1.0 + e) *
                                    approach_second_moment(vn, var_vn) * nnT;
  }
}

template <int N>
void BalloonProcess<N>::measure(const State& x, Vec4& h, Eigen::Matrix<double, 4, N>& H,
                                Mat4& R) const {
  h = x.template head<4>();
  H.setZero();
  H.template leftCols<4>().setIdentity();
  // At the estimate, not the observation: the observation's own noise would move sigma with it
  // (a far outlier would widen R and let itself in).
  const double s = sigma_at(x.template head<2>());
  R = (s * s) * Mat4::Identity();
}

template struct BalloonProcess<4>;
template struct BalloonProcess<5>;

template <int N>
void BalloonPositionMeasurement<N>::measure(const Eigen::Matrix<double, N, 1>& x, Vec2& h,
                                            Eigen::Matrix<double, 2, N>& H, Mat2& R) const {
  h = x.template head<2>();
  H.setZero();
  H.template leftCols<2>().setIdentity();
  // At the estimate, as for the whole state (BalloonProcess::measure).
  const double s = process.sigma_at(x.template head<2>());
  R = (s * s) * Mat2::Identity();
}

template struct BalloonPositionMeasurement<4>;
template struct BalloonPositionMeasurement<5>;

namespace {

// The core filter's settings: its gate is the quantile for the measurement's degrees of freedom.
KalmanSettings core_settings(const EkfSettings& s) {
  KalmanSettings k = s.kalman;
  if (s.measurement == Measurement::kPosition) k.gate_nis = s.gate_nis_position;
  return k;
}

const EkfSettings& checked(const EkfSettings& s) {
  if (s.measurement == Measurement::kPosition &&
      !(std::isfinite(s.initial_velocity_std) && s.initial_velocity_std > 0.0)) {
    throw std::invalid_argument("EkfSettings::initial_velocity_std: " +
                                std::to_string(s.initial_velocity_std) +
                                " (expected a positive finite number of m/s)");
  }
  return s;
}

}  // namespace

BalloonEkf::BalloonEkf(const BalloonModel& model, const EkfSettings& settings)
    : settings_(checked(settings)), f4_(core_settings(settings)), f5_(core_settings(settings)) {
  p4_.model = model;
  p4_.settings = settings;
  p5_.model = model;
  p5_.settings = settings;
}

void BalloonEkf::reset(double phi_told) {
  phi_told_ = phi_told;
  p4_.phi = phi_told;
  p5_.phi = phi_told;
  f4_ = ExtendedKalmanFilter<BalloonProcess<4>>(core_settings(settings_));
  f5_ = ExtendedKalmanFilter<BalloonProcess<5>>(core_settings(settings_));
  initialized_ = false;
  ever_initialized_ = false;
  rejected_in_a_row_ = 0;
  reinits_ = 0;
  contact_ticks_ = 0;
  robot_contact_ticks_ = 0;
}

void BalloonEkf::initialize(const Vec4& o, const Vec2& p_base) {
  p4_.p_base = p_base;
  p5_.p_base = p_base;
  // x0 = o0 is off by exactly the observation noise, so P0 = R is consistent; R is taken at o0,
  // the only position known yet. Unobserved, the velocity starts from its prior.
  const double s = p4_.sigma_at(o.head<2>());
  Vec4 z0 = o;
  Mat4 P0 = (s * s) * Mat4::Identity();
  if (settings_.measurement == Measurement::kPosition) {
    const double v = settings_.initial_velocity_std;
    z0.tail<2>().setZero();
    P0(2, 2) = v * v;
    P0(3, 3) = v * v;
  } else {
    P0(2, 2) += settings_.init_velocity_var;
    P0(3, 3) += settings_.init_velocity_var;
  }
  if (settings_.augment_phi) {
    Vec5 x0;
    x0 << z0, phi_told_;
    Mat5 P5 = Mat5::Zero();
    P5.topLeftCorner<4, 4>() = P0;
    const double sp = settings_.phi_noise * std::abs(phi_told_);
    P5(4, 4) = sp * sp;
    f5_.init(x0, P5);
  } else {
    f4_.init(z0, P0);
  }
  initialized_ = true;
  ever_initialized_ = true;
  rejected_in_a_row_ = 0;
}

void BalloonEkf::predict() {
  if (!initialized_) return;
  bool contact, healthy;
  if (settings_.augment_phi) {
    f5_.predict(p5_);
    contact = p5_.contacts.any();
    healthy = f5_.healthy();
  } else {
    f4_.predict(p4_);
    contact = p4_.contacts.any();
    healthy = f4_.healthy();
  }
  contact_ticks_ += contact ? 1 : 0;
  if (!healthy) initialized_ = false;  // the next finite observation re-initialises
}

// A prediction without an update (a tick the sensor lost the balloon, or whose observation was
// rejected) keeps its spread within
// the world's (position sd at most W / sqrt(12) per axis, a uniform spread over it) and within
// EkfSettings::max_speed_std. Left to grow over a long gap, the spread fed itself: every surface
// within three sds adds contact noise in proportion to the velocity spread, and more surfaces come
// within reach as the position spread grows; from one observation the covariance overflowed within
// 25 ticks. The bound is a congruence D P D with D diagonal (at most 1 on the bounded axes, 1
// elsewhere): P stays positive definite and keeps its correlations. It is not applied to the
// predictions before an update: a filter that observes must be free to be unsure of a velocity it
// is correcting (capping it there broke the position-only filter's consistency).
template <class Filter>
void BalloonEkf::bound_spread(Filter& filter) {
  const Vec2 world = p4_.model.map().world_size;
  const double cap[4] = {world.x() * world.x() / 12.0, world.y() * world.y() / 12.0,
                         settings_.max_speed_std * settings_.max_speed_std,
                         settings_.max_speed_std * settings_.max_speed_std};
  auto P = filter.P();
  bool bounded = false;
  for (int i = 0; i < 4; ++i) {
    if (P(i, i) > cap[i]) {
      const double d = std::sqrt(cap[i] / P(i, i));
      P.row(i) *= d;
      P.col(i) *= d;
      bounded = true;
    }
  }
  if (bounded) filter.set_covariance_unchecked(P);
}

bool BalloonEkf::measured_finite(const Vec4& o) const {
  return settings_.measurement == Measurement::kPosition ? o.head<2>().allFinite() : o.allFinite();
}

UpdateResult BalloonEkf::fold_in(const Vec4& o) {
  if (settings_.measurement == Measurement::kPosition) {
    const Vec2 p = o.head<2>();
    return settings_.augment_phi ? f5_.update(BalloonPositionMeasurement<5>{p5_}, p)
                                 : f4_.update(BalloonPositionMeasurement<4>{p4_}, p);
  }
  return settings_.augment_phi ? f5_.update(p5_, o) : f4_.update(p4_, o);
}

UpdateResult BalloonEkf::update(const Vec4& o, const Vec2& p_base) {
  if (!initialized_) {
    if (!measured_finite(o)) {
      // Counted like any rejected observation (the core rejects it before looking at its state).
      return fold_in(o);
    }
    if (ever_initialized_) ++reinits_;  // P had turned non-finite
    initialize(o, p_base);
    return UpdateResult();
  }
  p4_.p_base = p_base;
  p5_.p_base = p_base;
  const UpdateResult r = fold_in(o);
  if (r.outcome == UpdateOutcome::kRejectedGate || r.outcome == UpdateOutcome::kRejectedSingular) {
    // A run of rejections means the estimate, not the observations, went wrong.
    if (settings_.reinit_after_rejections > 0 &&
        ++rejected_in_a_row_ >= settings_.reinit_after_rejections) {
      initialize(o, p_base);
      ++reinits_;
    }
  } else if (r.accepted()) {
    rejected_in_a_row_ = 0;
  }
  return r;
}

UpdateResult BalloonEkf::step(const Vec4& o, const Vec2& p_base) {
  predict();
  const int reinits = reinits_;
  const UpdateResult r = update(o, p_base);
  // Rejected, and not re-initialised from the observation by a run of rejections: the prediction stands.
  if (!r.accepted() && reinits_ == reinits) bound_unupdated();
  return r;
}

UpdateResult BalloonEkf::step(const Vec4& o, const Vec2& p_base, const RobotBodies& bodies) {
  predict();
  apply_robot_contacts(bodies);
  const int reinits = reinits_;
  const UpdateResult r = update(o, p_base);
  // Rejected, and not re-initialised from the observation by a run of rejections: the prediction stands.
  if (!r.accepted() && reinits_ == reinits) bound_unupdated();
  return r;
}

void BalloonEkf::bound_unupdated() {
  if (!initialized_) return;
  if (settings_.augment_phi) {
    bound_spread(f5_);
  } else {
    bound_spread(f4_);
  }
}

void BalloonEkf::step_unobserved(const RobotBodies& bodies) {
  predict();
  apply_robot_contacts(bodies);
  bound_unupdated();
}

int BalloonEkf::apply_robot_contacts(const RobotBodies& bodies) {
  if (!initialized_) return 0;
  const BalloonMap& map = p4_.model.map();
  // On the state's z block; the augmented filter's phi terms are left as they are (what is added
  // is positive semi-definite, so P stays a covariance).
  auto apply = [&](auto& filter) {
    auto x = filter.x();
    auto P = filter.P();
    Vec4 z = x.template head<4>();
    Mat4 Pz = P.template topLeftCorner<4, 4>();
    const int touched = bc::apply_robot_contacts(bodies, map.balloon_radius, map.restitution,
                                                 settings_.robot_contact, z, Pz);
    x.template head<4>() = z;
    P.template topLeftCorner<4, 4>() = Pz;
    filter.set_mean(x);
    filter.set_covariance_unchecked(P);
    return touched;
  };
  const int touched = settings_.augment_phi ? apply(f5_) : apply(f4_);
  robot_contact_ticks_ += touched > 0 ? 1 : 0;
  return touched;
}

Vec4 BalloonEkf::z() const { return settings_.augment_phi ? Vec4(f5_.x().head<4>()) : f4_.x(); }

Mat4 BalloonEkf::Sigma() const {
  return settings_.augment_phi ? Mat4(f5_.P().topLeftCorner<4, 4>()) : f4_.P();
}

double BalloonEkf::phi() const { return settings_.augment_phi ? f5_.x()[4] : phi_told_; }

double BalloonEkf::phi_var() const { return settings_.augment_phi ? f5_.P()(4, 4) : 0.0; }

Vec5 BalloonEkf::mean5() const {
  if (settings_.augment_phi) return f5_.x();
  Vec5 m;
  m << f4_.x(), phi_told_;
  return m;
}

Mat5 BalloonEkf::cov5() const {
  if (settings_.augment_phi) return f5_.P();
  Mat5 P = Mat5::Zero();
  P.topLeftCorner<4, 4>() = f4_.P();
  return P;
}

bool BalloonEkf::last_contact() const {
  return settings_.augment_phi ? p5_.contacts.any() : p4_.contacts.any();
}

EkfStats BalloonEkf::stats() const {
  EkfStats s;
  s.kalman = settings_.augment_phi ? f5_.counters() : f4_.counters();
  s.reinits = reinits_;
  s.contact_ticks = contact_ticks_;
  s.robot_contact_ticks = robot_contact_ticks_;
  return s;
}

}  // namespace bc
