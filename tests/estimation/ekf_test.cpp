// The EKF's numerics: on a linear model it is the closed-form Kalman filter (explicit inverse,
// simple covariance update) to 1e-10; P stays symmetric positive definite over 10 000 ticks; the gate
// rejects non-finite observations and far outliers and counts them; the repair restores a positive
// definite P. The position-only measurement: NaN velocities folded in, a NaN position rejected, the
// velocity's prior, the 2-dof gate, and the velocity learned from positions alone as a straight
// line's fit predicts. A tick without an observation predicts as the closed form and updates nothing.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/scene.hpp"
#include "estimation/still_air.hpp"
#include "planning/estimation/ekf.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

// A linear model x' = A x + w, o = H x + v for the filter core.
template <int N, int M>
struct LinearModel {
  static constexpr int kStateDim = N;
  static constexpr int kObsDim = M;
  using State = Eigen::Matrix<double, N, 1>;
  using Cov = Eigen::Matrix<double, N, N>;
  Cov A, Q;
  Eigen::Matrix<double, M, N> H;
  Eigen::Matrix<double, M, M> R;
  void predict(const State& x, const Cov&, State& x_next, Cov& F, Cov& Q_) const {
    x_next = A * x;
    F = A;
    Q_ = Q;
  }
  void measure(const State& x, Eigen::Matrix<double, M, 1>& h, Eigen::Matrix<double, M, N>& H_,
               Eigen::Matrix<double, M, M>& R_) const {
    h = H * x;
    H_ = H;
    R_ = R;
  }
};

template <int N>
Eigen::Matrix<double, N, N> random_spd(Rng& rng, double scale) {
  Eigen::Matrix<double, N, N> B;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) B(i, j) = rng.normal();
  return scale * (B * B.transpose() / N + 0.1 * Eigen::Matrix<double, N, N>::Identity());
}

template <int N, int M>
void check_against_closed_form(std::uint64_t seed) {
  using Model = LinearModel<N, M>;
  using State = typename Model::State;
  using Cov = typename Model::Cov;
  using Obs = Eigen::Matrix<double, M, 1>;
  Rng rng(seed);
  Model m;
  // A damped rotation-like dynamics with some coupling.
  m.A = Cov::Identity();
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) m.A(i, j) += 0.1 * rng.normal();
  m.Q = random_spd<N>(rng, 0.01);
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < N; ++j) m.H(i, j) = rng.normal();
  m.R = random_spd<M>(rng, 0.5);

  KalmanSettings ks;
  ks.gate_nis = 0.0;  // no gate: every observation is folded in, as in the closed form
  ExtendedKalmanFilter<Model> ekf(ks);
  State x = State::Zero();
  Cov P = random_spd<N>(rng, 1.0);
  ekf.init(x, P);

  State truth = State::Zero();
  for (int t = 0; t < 200; ++t) {
    for (int i = 0; i < N; ++i) truth[i] = 0.9 * truth[i] + rng.normal();
    Obs o = m.H * truth;
    for (int i = 0; i < M; ++i) o[i] += rng.normal();

    // The textbook filter: x- = A x, P- = A P A^T + Q, K = P- H^T (H P- H^T + R)^-1,
    // x = x- + K (o - H x-), P = (I - K H) P-.
    x = m.A * x;
    P = m.A * P * m.A.transpose() + m.Q;
    const Eigen::Matrix<double, N, M> K =
        P * m.H.transpose() * (m.H * P * m.H.transpose() + m.R).inverse();
    x = x + K * (o - m.H * x);
    P = (Cov::Identity() - K * m.H) * P;

    ekf.predict(m);
    const UpdateResult r = ekf.update(m, o);
    ASSERT_TRUE(r.accepted());
    const double sx = 1.0 + x.cwiseAbs().maxCoeff();
    const double sp = 1.0 + P.cwiseAbs().maxCoeff();
    ASSERT_LE((ekf.x() - x).cwiseAbs().maxCoeff(), 1e-10 * sx) << "tick " << t;
    ASSERT_LE((ekf.P() - P).cwiseAbs().maxCoeff(), 1e-10 * sp) << "tick " << t;
  }
  EXPECT_EQ(ekf.counters().repairs, 0);
  EXPECT_EQ(ekf.counters().updates, 200);
}

TEST(ExtendedKalmanFilter, OnALinearModelEqualsTheClosedFormKalmanFilter) {
  check_against_closed_form<4, 4>(1);  // the balloon's dimensions
  check_against_closed_form<4, 2>(2);  // a partial observation (H not square)
  check_against_closed_form<5, 4>(3);  // the augmented dimensions
}

TEST(ExtendedKalmanFilter, TheNisIsTheInnovationsMahalanobisDistance) {
  // One update by hand: P = I, R = I, H = I: S = 2 I, NIS = |nu|^2 / 2.
  LinearModel<4, 4> m;
  m.A = Mat4::Identity();
  m.Q = Mat4::Zero();
  m.H = Mat4::Identity();
  m.R = Mat4::Identity();
  ExtendedKalmanFilter<LinearModel<4, 4>> ekf;
  ekf.init(Vec4::Zero(), Mat4::Identity());
  const UpdateResult r = ekf.update(m, Vec4(1.0, 2.0, -1.0, 0.5));
  EXPECT_NEAR(r.nis, (1.0 + 4.0 + 1.0 + 0.25) / 2.0, 1e-14);
  // K = 1/2 I: x = o / 2, P = I / 2.
  EXPECT_NEAR(ekf.x()[1], 1.0, 1e-15);
  EXPECT_NEAR(ekf.P()(0, 0), 0.5, 1e-15);
}

// The balloon in the paper scene, truth simulated with the model plus process noise.
struct BalloonRun {
  Scene scene = paper_scene();
  BalloonModel g{make_wind_field(scene), make_balloon_map(scene), scene.dt};
  EkfSettings settings;
  Vec2 base = Vec2(0.5, 0.5);

  Vec4 noisy_observation(const Vec4& z, Rng& rng) const {
    const double s = settings.observation_noise * (base - z.head<2>()).norm();
    Vec4 o = z;
    for (int k = 0; k < 4; ++k) o[k] += s * rng.normal();
    return o;
  }
  Vec4 process_noise(Rng& rng) const {
    return Vec4(std::sqrt(settings.q_pos) * rng.normal(), std::sqrt(settings.q_pos) * rng.normal(),
                std::sqrt(settings.q_vel) * rng.normal(), std::sqrt(settings.q_vel) * rng.normal());
  }
};

TEST(BalloonEkf, CovarianceStaysSymmetricPositiveDefiniteOver10000Ticks) {
  for (const Measurement measures : {Measurement::kState, Measurement::kPosition})
  for (bool augment : {false, true}) {
    SCOPED_TRACE(measures == Measurement::kState ? "measures the state" : "measures the position");
    BalloonRun run;
    run.settings.augment_phi = augment;
    run.settings.measurement = measures;
    BalloonEkf ekf(run.g, run.settings);
    ekf.reset(-1.1);
    Rng rng(5, Stream::kObservation), wrng(5, Stream::kTurbulence);
    Vec4 z(1.0, 2.5, 0.1, -0.2);
    double min_eig = std::numeric_limits<double>::infinity();
    for (int t = 0; t < 10000; ++t) {
      if (t > 0) z = run.g.step(z, -1.0) + run.process_noise(wrng);
      ekf.step(run.noisy_observation(z, rng), run.base);
      const Mat5 P = ekf.cov5();
      const int n = augment ? 5 : 4;
      const Eigen::MatrixXd Pn = P.topLeftCorner(n, n);
      ASSERT_TRUE((Pn - Pn.transpose()).isZero(0.0)) << "tick " << t;  // exactly symmetric
      const Eigen::LLT<Eigen::MatrixXd> llt(Pn);
      ASSERT_EQ(llt.info(), Eigen::Success) << "tick " << t;
      min_eig = std::min(min_eig, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Pn).eigenvalues()[0]);
    }
    EXPECT_GT(min_eig, 0.0);
    EXPECT_EQ(ekf.stats().kalman.repairs, 0) << "the filter never needed a repair";
    EXPECT_GT(ekf.stats().contact_ticks, 0) << "the run went through contacts";
  }
}

TEST(BalloonEkf, TheGateRejectsNonFiniteObservationsAndFarOutliersAndCountsThem) {
  BalloonRun run;
  BalloonEkf ekf(run.g, run.settings);
  ekf.reset(-1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  // A non-finite first observation cannot initialise the filter.
  EXPECT_EQ(ekf.step(Vec4(nan, 2.0, 0.0, 0.0), run.base).outcome, UpdateOutcome::kRejectedNonFinite);
  EXPECT_FALSE(ekf.initialized());
  Vec4 z(2.5, 3.5, 0.3, 0.0);
  ekf.step(z, run.base);
  ASSERT_TRUE(ekf.initialized());

  for (const Vec4& bad : {Vec4(nan, 3.5, 0.3, 0.0), Vec4(2.5, inf, 0.3, 0.0), Vec4(2.5, 3.5, -inf, nan)}) {
    ekf.predict();
    z = run.g.step(z, -1.0);
    const Vec4 before = ekf.z();
    const Mat4 P_before = ekf.Sigma();
    const UpdateResult r = ekf.update(bad, run.base);
    EXPECT_EQ(r.outcome, UpdateOutcome::kRejectedNonFinite);
    EXPECT_TRUE(ekf.z().allFinite());
    EXPECT_EQ(ekf.z(), before);  // never folded in
    EXPECT_EQ(ekf.Sigma(), P_before);
  }
  EXPECT_EQ(ekf.stats().kalman.rejected_nonfinite, 4);

  // An outlier 20 m away: with sigma about 0.7 m at this distance the NIS is in the hundreds.
  ekf.predict();
  z = run.g.step(z, -1.0);
  const Vec4 before = ekf.z();
  const UpdateResult r = ekf.update(z + Vec4(20.0, -15.0, 0.0, 0.0), run.base);
  EXPECT_EQ(r.outcome, UpdateOutcome::kRejectedGate);
  EXPECT_GT(r.nis, kChi2_4dof_999);
  EXPECT_EQ(ekf.z(), before);
  EXPECT_EQ(ekf.stats().kalman.rejected_gate, 1);

  // The next good observation is folded in.
  ekf.predict();
  z = run.g.step(z, -1.0);
  EXPECT_TRUE(ekf.update(z, run.base).accepted());
  EXPECT_EQ(ekf.stats().kalman.rejected(), 5);
  EXPECT_EQ(ekf.stats().reinits, 0);
}

TEST(BalloonEkf, ARunOfRejectionsReinitialisesFromTheObservation) {
  BalloonRun run;
  BalloonEkf ekf(run.g, run.settings);
  ekf.reset(-1.0);
  ekf.step(Vec4(2.5, 3.5, 0.3, 0.0), run.base);
  // The balloon "teleports": every observation is far from the prediction.
  const Vec4 far(25.0, -10.0, 3.0, 3.0);
  for (int i = 0; i < run.settings.reinit_after_rejections; ++i) ekf.step(far, run.base);
  EXPECT_EQ(ekf.stats().reinits, 1);
  EXPECT_EQ(ekf.stats().kalman.rejected_gate, run.settings.reinit_after_rejections);
  EXPECT_EQ(ekf.z(), far);
}

TEST(ExtendedKalmanFilter, TheRepairRestoresAPositiveDefiniteCovariance) {
  using Filter = ExtendedKalmanFilter<LinearModel<4, 4>>;
  Filter ekf;
  ekf.init(Vec4::Zero(), Mat4::Identity());
  EXPECT_FALSE(ekf.repair());  // nothing to repair
  EXPECT_EQ(ekf.counters().repairs, 0);

  // A rotated diag(1, 2, -0.5, 3), slightly asymmetric: not positive definite.
  Rng rng(3);
  Mat4 B;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) B(i, j) = rng.normal();
  const Eigen::HouseholderQR<Mat4> qr(B);
  const Mat4 U = qr.householderQ();
  const Vec4 lambda(1.0, 2.0, -0.5, 3.0);
  Mat4 bad = U * lambda.asDiagonal() * U.transpose();
  bad(0, 1) += 1e-9;
  ekf.set_covariance_unchecked(bad);
  EXPECT_FALSE(Filter::positive_definite(bad));

  EXPECT_TRUE(ekf.repair());
  EXPECT_EQ(ekf.counters().repairs, 1);
  const Mat4 P = ekf.P();
  EXPECT_TRUE((P - P.transpose()).isZero(0.0));
  EXPECT_EQ(Eigen::LLT<Mat4>(P).info(), Eigen::Success);
  // The positive eigenvalues survive (to the 1e-9 asymmetry), the negative one is floored.
  const Vec4 ev = Eigen::SelfAdjointEigenSolver<Mat4>(P).eigenvalues();
  EXPECT_NEAR(ev[0], ekf.settings().eigen_floor, 1e-8);
  EXPECT_NEAR(ev[1], 1.0, 1e-8);
  EXPECT_NEAR(ev[2], 2.0, 1e-8);
  EXPECT_NEAR(ev[3], 3.0, 1e-8);
}

TEST(BalloonEkf, InitialisesFromTheFirstObservationWithItsNoise) {
  BalloonRun run;
  run.settings.augment_phi = true;
  BalloonEkf ekf(run.g, run.settings);
  ekf.reset(-1.2);
  const Vec4 o(3.5, 4.5, 0.2, -0.1);
  ekf.step(o, run.base);
  EXPECT_EQ(ekf.z(), o);
  // sigma = 0.2 |(0.5, 0.5) - (3.5, 4.5)| = 0.2 * 5 = 1: P0 = I4; phi's variance (0.2 * 1.2)^2.
  EXPECT_LE((ekf.Sigma() - Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_DOUBLE_EQ(ekf.phi(), -1.2);
  EXPECT_NEAR(ekf.phi_var(), 0.24 * 0.24, 1e-15);
}

}  // namespace
}  // namespace bc

namespace bc {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(BalloonEkf, ThePositionMeasurementObservesThePositionWithTheNoiseAtTheEstimate) {
  // Base (0.5, 0.5), estimate at (3.5, 4.5): sigma = 0.2 * 5 = 1, whatever the observation.
  BalloonProcess<5> process;
  process.p_base = Vec2(0.5, 0.5);
  const BalloonPositionMeasurement<5> sensor{process};
  Vec5 x;
  x << 3.5, 4.5, 0.3, -0.2, -1.1;
  Vec2 h;
  Eigen::Matrix<double, 2, 5> H;
  Mat2 R;
  sensor.measure(x, h, H, R);
  EXPECT_EQ(h, Vec2(3.5, 4.5));
  Eigen::Matrix<double, 2, 5> H_expected;
  H_expected << 1, 0, 0, 0, 0,
                0, 1, 0, 0, 0;
  EXPECT_EQ(H, H_expected);  // the velocities' and phi's columns zero
  EXPECT_NEAR(R(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(R(1, 1), 1.0, 1e-15);
  EXPECT_EQ(R(0, 1), 0.0);
}

TEST(BalloonEkf, PositionOnlyObservationsWithNanVelocitiesAreFoldedInAndTheirVelocitiesIgnored) {
  BalloonRun run;
  // The whole-state filter rejects such an observation: the bug the position measurement removes.
  BalloonEkf state(run.g, run.settings);
  state.reset(-1.0);
  EXPECT_EQ(state.step(Vec4(2.5, 3.5, kNan, kNan), run.base).outcome, UpdateOutcome::kRejectedNonFinite);
  EXPECT_FALSE(state.initialized());

  run.settings.measurement = Measurement::kPosition;
  BalloonEkf a(run.g, run.settings), b(run.g, run.settings);
  a.reset(-1.0);
  b.reset(-1.0);
  Rng rng(7, Stream::kObservation);
  Vec4 z(2.5, 3.5, 0.3, 0.0);
  for (int t = 0; t < 20; ++t) {
    if (t > 0) z = run.g.step(z, -1.0);
    const Vec4 o = run.noisy_observation(z, rng);
    // Velocities NaN for one filter, arbitrary for the other: the same estimate, bit for bit.
    const UpdateResult ra = a.step(Vec4(o[0], o[1], kNan, kNan), run.base);
    const UpdateResult rb = b.step(Vec4(o[0], o[1], 1e6 * (t + 1), -kInf), run.base);
    ASSERT_TRUE(ra.accepted()) << "tick " << t;
    EXPECT_EQ(ra.nis, rb.nis);
    EXPECT_EQ(a.z(), b.z());
    EXPECT_EQ(a.Sigma(), b.Sigma());
  }
  EXPECT_EQ(a.stats().kalman.updates, 19);  // every tick after the initialising one
  EXPECT_EQ(a.stats().kalman.rejected(), 0);
  EXPECT_NE(a.z()[2], 0.0);  // the velocity moved off its prior's mean

  // A non-finite position is rejected, counted, and never folded in.
  for (const Vec4& bad :
       {Vec4(kNan, 3.5, 0.1, 0.1), Vec4(2.5, kInf, 0.0, 0.0), Vec4(kNan, kNan, kNan, kNan)}) {
    a.predict();
    const Vec4 before = a.z();
    const Mat4 P_before = a.Sigma();
    EXPECT_EQ(a.update(bad, run.base).outcome, UpdateOutcome::kRejectedNonFinite);
    EXPECT_EQ(a.z(), before);
    EXPECT_EQ(a.Sigma(), P_before);
  }
  EXPECT_EQ(a.stats().kalman.rejected_nonfinite, 3);

  // Nor can it initialise the filter.
  BalloonEkf c(run.g, run.settings);
  c.reset(-1.0);
  EXPECT_EQ(c.step(Vec4(kNan, 3.5, 0.0, 0.0), run.base).outcome, UpdateOutcome::kRejectedNonFinite);
  EXPECT_FALSE(c.initialized());
  EXPECT_EQ(c.stats().kalman.rejected_nonfinite, 1);
  c.step(Vec4(2.5, 3.5, kNan, kNan), run.base);
  EXPECT_TRUE(c.initialized());
}

TEST(BalloonEkf, TheFirstPositionOnlyObservationTakesTheVelocityFromItsPrior) {
  for (bool augment : {false, true})
  for (double v_std : {0.0, 0.3}) {  // 0: the default
    BalloonRun run;
    run.settings.measurement = Measurement::kPosition;
    run.settings.augment_phi = augment;
    if (v_std > 0.0) run.settings.initial_velocity_std = v_std;
    const double v = v_std > 0.0 ? v_std : 0.5;  // the documented default
    BalloonEkf ekf(run.g, run.settings);
    ekf.reset(-1.2);
    ekf.step(Vec4(3.5, 4.5, 0.7, -0.4), run.base);
    EXPECT_EQ(ekf.z(), Vec4(3.5, 4.5, 0.0, 0.0));
    // sigma = 0.2 |(0.5, 0.5) - (3.5, 4.5)| = 1: P0 = diag(1, 1, v^2, v^2), no cross terms.
    Mat4 P0 = Mat4::Zero();
    P0.diagonal() << 1.0, 1.0, v * v, v * v;
    EXPECT_LE((ekf.Sigma() - P0).cwiseAbs().maxCoeff(), 1e-12) << "augment " << augment << ", v " << v;
    if (augment) {
      EXPECT_NEAR(ekf.phi_var(), 0.24 * 0.24, 1e-15);
      EXPECT_TRUE(ekf.cov5().row(4).head<4>().isZero(0.0));
    }
  }
}

TEST(BalloonEkf, ARunOfRejectionsReinitialisesThePositionOnlyFilterWithTheVelocitysPrior) {
  BalloonRun run;
  run.settings.measurement = Measurement::kPosition;
  BalloonEkf ekf(run.g, run.settings);
  ekf.reset(-1.0);
  ekf.step(Vec4(2.5, 3.5, kNan, kNan), run.base);
  for (int i = 0; i < 10; ++i) ekf.step(Vec4(2.5, 3.5, kNan, kNan), run.base);
  // The velocity and its variance have moved off the prior's.
  ASSERT_NE(ekf.z()[2], 0.0);
  ASSERT_GT(std::abs(ekf.Sigma()(2, 2) - 0.25), 0.01);
  const Vec4 far(2.5, -12.5, kNan, kNan);  // 16 m off: sigma about 2.6 m there, NIS in the tens
  for (int i = 0; i < run.settings.reinit_after_rejections; ++i) ekf.step(far, run.base);
  EXPECT_EQ(ekf.stats().reinits, 1);
  EXPECT_EQ(ekf.stats().kalman.rejected_gate, run.settings.reinit_after_rejections);
  EXPECT_EQ(ekf.z(), Vec4(2.5, -12.5, 0.0, 0.0));
  // sigma = 0.2 |(0.5, 0.5) - (2.5, -12.5)| = 0.2 sqrt(173).
  EXPECT_NEAR(ekf.Sigma()(0, 0), 0.04 * 173.0, 1e-12);
  EXPECT_NEAR(ekf.Sigma()(2, 2), 0.25, 1e-15);
}

TEST(BalloonEkf, ThePositionOnlyGateIsTheTwoDofQuantile) {
  // An innovation of NIS 16 fails the 2-dof gate (13.82) though it would pass the 4-dof one (18.47);
  // one of NIS 12 passes. S = Sigma_pp + sigma^2 I2, sigma at the predicted estimate.
  ASSERT_GT(16.0, kChi2_2dof_999);
  ASSERT_LT(16.0, kChi2_4dof_999);
  BalloonRun run;
  run.settings.measurement = Measurement::kPosition;
  BalloonEkf ekf(run.g, run.settings);
  ekf.reset(-1.0);
  ekf.step(Vec4(2.5, 3.5, kNan, kNan), run.base);
  ekf.predict();
  const Vec2 p = ekf.z().head<2>();
  const double sigma = 0.2 * (run.base - p).norm();
  const Mat2 S = ekf.Sigma().topLeftCorner<2, 2>() + sigma * sigma * Mat2::Identity();
  const double s_xx = S.inverse()(0, 0);
  auto observation_at = [&](double nis) {
    return Vec4(p.x() + std::sqrt(nis / s_xx), p.y(), kNan, kNan);  // NIS = d^2 (S^-1)_xx
  };
  BalloonEkf other = ekf;
  const UpdateResult r16 = other.update(observation_at(16.0), run.base);
  EXPECT_EQ(r16.outcome, UpdateOutcome::kRejectedGate);
  EXPECT_NEAR(r16.nis, 16.0, 1e-9);
  const UpdateResult r12 = ekf.update(observation_at(12.0), run.base);
  EXPECT_TRUE(r12.accepted());
  EXPECT_NEAR(r12.nis, 12.0, 1e-9);
}

TEST(BalloonEkf, APositionOnlyFilterRefusesAVelocityPriorThatIsNotPositive) {
  BalloonRun run;
  run.settings.measurement = Measurement::kPosition;
  for (double bad : {0.0, -0.5, kNan, kInf}) {
    run.settings.initial_velocity_std = bad;
    try {
      BalloonEkf ekf(run.g, run.settings);
      ADD_FAILURE() << "accepted initial_velocity_std " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("initial_velocity_std"), std::string::npos) << e.what();
    }
  }
  run.settings.measurement = Measurement::kState;  // unread there
  EXPECT_NO_THROW(BalloonEkf(run.g, run.settings));
}

TEST(BalloonEkf, WithThePositionAloneTheVelocityConvergesAsAStraightLineFitPredicts) {
  // Still air, walls 20 m away, no obstacles, no process noise and a constant sigma (noise 0, the
  // 0.2 m floor), no gate: per axis the filter is exactly the constant-velocity model observed at
  // ticks 0..N. At tick N, p_t = p_N - (N - t) dt v_N, so with the prior v ~ N(0, 0.5^2) the
  // posterior's information is
  //   J = diag(0, 1 / 0.5^2) + sum_{t=0..N} [1, -(N - t) dt]^T [1, -(N - t) dt] / sigma^2,
  // and its covariance J^-1. The truth's velocity drawn from the prior, the velocity errors over
  // many runs have the variance (J^-1)_vv.
  constexpr int kTicks = 30, kRuns = 400;
  const double dt = 0.1, sigma = 0.2, v_prior = 0.5;
  Scene scene = paper_scene();
  scene.obstacles.clear();
  scene.world_size = Vec2(40.0, 40.0);
  const BalloonModel g(test::still_air(), make_balloon_map(scene), dt);
  EkfSettings settings;
  settings.measurement = Measurement::kPosition;
  settings.observation_noise = 0.0;
  settings.sigma_floor = sigma;
  settings.q_pos = 0.0;
  settings.q_vel = 0.0;
  settings.gate_nis_position = 0.0;
  ASSERT_EQ(settings.initial_velocity_std, v_prior);

  Mat2 J = Mat2::Zero();
  J(1, 1) = 1.0 / (v_prior * v_prior);
  for (int t = 0; t <= kTicks; ++t) {
    const Vec2 row(1.0, -(kTicks - t) * dt);
    J += row * row.transpose() / (sigma * sigma);
  }
  const Mat2 post = J.inverse();
  const double sd_v = std::sqrt(post(1, 1));
  EXPECT_LT(sd_v, 0.1 * v_prior);  // 0.040 m/s: the positions alone pin the velocity down

  BalloonEkf ekf(g, settings);
  const Vec2 base(20.0, 5.0);
  Rng start(11, Stream::kStart), obs(11, Stream::kObservation);
  double sum_sq = 0.0;
  int n = 0;
  for (int run = 0; run < kRuns; ++run) {
    ekf.reset(-1.0);
    Vec4 z(20.0, 20.0, v_prior * start.normal(), v_prior * start.normal());
    for (int t = 0; t <= kTicks; ++t) {
      if (t > 0) z = g.step(z, -1.0);
      ekf.step(Vec4(z[0] + sigma * obs.normal(), z[1] + sigma * obs.normal(), kNan, kNan), base);
    }
    ASSERT_EQ(ekf.stats().contact_ticks, 0);
    // The filter's covariance is the closed form's, each axis alone.
    const Mat4 P = ekf.Sigma();
    for (int axis = 0; axis < 2; ++axis) {
      ASSERT_NEAR(P(axis, axis), post(0, 0), 1e-9 * post(0, 0)) << "run " << run;
      ASSERT_NEAR(P(axis, 2 + axis), post(0, 1), 1e-9 * std::abs(post(0, 1)));
      ASSERT_NEAR(P(2 + axis, 2 + axis), post(1, 1), 1e-9 * post(1, 1));
    }
    ASSERT_NEAR(P(0, 1), 0.0, 1e-15);
    ASSERT_NEAR(P(2, 3), 0.0, 1e-15);
    for (int k = 2; k < 4; ++k) {
      sum_sq += (z[k] - ekf.z()[k]) * (z[k] - ekf.z()[k]);
      ++n;
    }
  }
  // 800 errors: the RMS's relative standard deviation is about 1 / sqrt(2 * 800) = 2.5 %.
  const double rms = std::sqrt(sum_sq / n);
  EXPECT_NEAR(rms, sd_v, 0.1 * sd_v);
  std::printf("[ velocity ] after %d ticks: RMS error %.4f m/s, closed form %.4f m/s (prior %.2f)\n",
              kTicks, rms, sd_v, v_prior);
}

// A tick without an observation: the filter predicts and does not update. In still air, far from
// walls and the robot, the prediction is the constant-velocity model's closed form: with
// F = [I dt I; 0 I] (p' = p + dt v' and v' = v), z' = F z and P' = F P F^T + Q,
// Q = diag(q_pos, q_pos, q_vel + k, q_vel + k) plus the kick's k [dt^2, dt; dt, 1] per axis
// (k = turbulence^2 dt), and phi's random walk q_phi when it is learned.
TEST(BalloonEkf, WithoutAnObservationItPredictsAsTheClosedFormAndDoesNotUpdate) {
  Scene scene = paper_scene();
  scene.obstacles.clear();
  scene.world_size = Vec2(40.0, 40.0);
  const double dt = 0.1;
  const BalloonModel g(test::still_air(), make_balloon_map(scene), dt);
  RobotBodies far;
  for (MovingCapsule& c : far.parts) c = {Vec2(30.0, 5.0), Vec2(30.0, 5.0), Vec2::Zero(), Vec2::Zero(), 0.25};
  for (const bool augment : {false, true}) {
    SCOPED_TRACE(augment ? "phi learned" : "phi fixed");
    EkfSettings settings;
    settings.turbulence = 0.5;
    settings.augment_phi = augment;
    BalloonEkf ekf(g, settings);
    ekf.reset(-1.0);
    // Not initialised yet: nothing to predict.
    ekf.step_unobserved(far);
    EXPECT_FALSE(ekf.initialized());
    EXPECT_EQ(ekf.stats().kalman.predictions, 0);

    // The base 1.5 m from the balloon: sigma 0.3 m, so that even the grown spread stays far from
    // the walls 20 m away (the prediction adds noise for surfaces within 3 of its sigmas).
    const Vec2 base(20.0, 18.5);
    const Vec4 o0(20.0, 20.0, 0.4, -0.3);
    ekf.step(o0, base, far);
    ASSERT_TRUE(ekf.initialized());
    const double s0 = 0.2 * (base - o0.head<2>()).norm();  // 0.3 m
    Vec4 z = o0;
    Mat4 P = s0 * s0 * Mat4::Identity();
    double phi_var = 0.2 * 0.2;  // (phi_noise |phi_told|)^2

    Mat4 F = Mat4::Identity();
    F(0, 2) = F(1, 3) = dt;
    const double k = settings.turbulence * settings.turbulence * dt;
    Mat4 Q = Mat4::Zero();
    for (int axis = 0; axis < 2; ++axis) {
      Q(axis, axis) = settings.q_pos + k * dt * dt;
      Q(2 + axis, 2 + axis) = settings.q_vel + k;
      Q(axis, 2 + axis) = Q(2 + axis, axis) = k * dt;
    }
    for (int t = 1; t <= 20; ++t) {
      ekf.step_unobserved(far);
      z = F * z;
      P = F * P * F.transpose() + Q;
      phi_var += settings.q_phi;
      ASSERT_LE((ekf.z() - z).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + z.cwiseAbs().maxCoeff())) << "tick " << t;
      ASSERT_LE((ekf.Sigma() - P).cwiseAbs().maxCoeff(), 1e-12 * P.cwiseAbs().maxCoeff()) << "tick " << t;
    }
    if (augment) {
      EXPECT_NEAR(ekf.phi_var(), phi_var, 1e-15);
      EXPECT_EQ(ekf.phi(), -1.0);
    }
    const EkfStats st = ekf.stats();
    EXPECT_EQ(st.kalman.predictions, 20);
    EXPECT_EQ(st.kalman.updates, 0);
    EXPECT_EQ(st.kalman.rejected(), 0);
    EXPECT_EQ(st.contact_ticks, 0);
    EXPECT_EQ(st.robot_contact_ticks, 0);
    // The next observation is folded in as usual, against the P grown over 20 ticks.
    EXPECT_TRUE(ekf.step(Vec4(z[0] + 0.5, z[1] - 0.5, 0.4, -0.3), base, far).accepted());
    EXPECT_EQ(ekf.stats().kalman.updates, 1);
  }
}

}  // namespace
}  // namespace bc

namespace bc {
namespace {

// Many ticks without an observation: the prediction's spread is bounded by the world (position sd
// at most W / sqrt(12) per axis: a variance of 36 / 12 = 3 m^2 in the paper's 6 m world) and by
// max_speed_std (5 m/s: 25 m^2/s^2), and stays finite and positive definite. Unbounded, the contact
// noise of the surfaces within reach fed on the velocity spread, and the covariance overflowed
// within 25 ticks (tests/sim/test_lost_observations.cpp saw it as a lost estimate).
TEST(BalloonEkf, ManyTicksWithoutAnObservationKeepTheSpreadWithinTheWorldAndTheSpeedBound) {
  const Scene scene = paper_scene();
  const BalloonModel g(make_wind_field(scene), make_balloon_map(scene), scene.dt);
  RobotBodies far;
  for (MovingCapsule& c : far.parts) c = {Vec2(-30.0, -30.0), Vec2(-30.0, -30.0), Vec2::Zero(), Vec2::Zero(), 0.25};
  for (const bool augment : {false, true}) {
    SCOPED_TRACE(augment ? "phi learned" : "phi fixed");
    EkfSettings settings;
    settings.augment_phi = augment;
    ASSERT_EQ(settings.max_speed_std, 5.0);
    BalloonEkf ekf(g, settings);
    ekf.reset(scene.wind.phi);
    // Observed once from the far corner: sigma 0.2 * 4.95 m, about 1 m on every axis.
    ekf.step(Vec4(4.0, 4.0, 0.9, -0.8), Vec2(0.5, 0.5), far);
    ASSERT_TRUE(ekf.initialized());
    double widest_v = 0.0;
    for (int t = 0; t < 200; ++t) {
      ekf.step_unobserved(far);
      ASSERT_TRUE(ekf.initialized()) << "tick " << t;
      const Mat4 S = ekf.Sigma();
      ASSERT_TRUE(S.allFinite() && ekf.z().allFinite()) << "tick " << t;
      EXPECT_LE(S(0, 0), 3.0 * (1 + 1e-12)) << "tick " << t;
      EXPECT_LE(S(1, 1), 3.0 * (1 + 1e-12)) << "tick " << t;
      EXPECT_LE(S(2, 2), 25.0 * (1 + 1e-12)) << "tick " << t;
      EXPECT_LE(S(3, 3), 25.0 * (1 + 1e-12)) << "tick " << t;
      EXPECT_GT(Eigen::LDLT<Mat4>(S).vectorD().minCoeff(), 0.0) << "tick " << t;
      widest_v = std::max(widest_v, S(2, 2));
      // The mean stays inside the world (its walls reflect it).
      EXPECT_TRUE(ekf.z().x() >= 0.0 && ekf.z().x() <= 6.0 && ekf.z().y() >= 0.0 && ekf.z().y() <= 6.0) << "tick " << t;
    }
    // The bound was reached, not merely respected by a spread that stayed small.
    EXPECT_NEAR(widest_v, 25.0, 1e-9);
  }
}

}  // namespace
}  // namespace bc
