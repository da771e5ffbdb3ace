// One node of the backward pass (ilqr_detail::gain_and_value): the feedback gain and the value
// update through the box-QP's L D L^T factor, against the dense textbook forms computed here from
// the free set alone: K = -H_ff^{-1} Qux,f (zero on the clamped rows) and Tassa's update for any
// k, K, with and without damping, with and without clamped controls.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <vector>

#include "planning/control/ilqr.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

template <int N>
Eigen::Matrix<double, N, N> random_spd(Rng& rng, double floor) {
  Eigen::Matrix<double, N, N> M;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) M(i, j) = rng.uniform(-1.0, 1.0);
  return M * M.transpose() + floor * Eigen::Matrix<double, N, N>::Identity();
}

TEST(IlqrValueUpdate, MatchesTheDenseFormsOnTheFreeSet) {
  using D = HolonomicArm;
  constexpr int nx = D::kStates, nu = D::kControls;
  Rng rng(77);
  int clamped_nodes = 0, damped_nodes = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Expansion<D> q;
    q.Qxx = random_spd<nx>(rng, 0.1);
    q.Quu = random_spd<nu>(rng, 0.05);
    for (int i = 0; i < nx; ++i) q.Qx[i] = rng.uniform(-2.0, 2.0);
    for (int i = 0; i < nu; ++i) q.Qu[i] = rng.uniform(-2.0, 2.0);
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nx; ++j) q.Qux(i, j) = rng.uniform(-1.0, 1.0);
    const double mu = trial % 2 == 0 ? 0.0 : rng.uniform(0.01, 2.0);
    Vec4 lo, hi;
    for (int i = 0; i < nu; ++i) {
      const double half = trial % 3 == 0 ? 100.0 : rng.uniform(0.05, 1.0);  // a third unconstrained
      lo[i] = -half;
      hi[i] = half;
    }
    Mat4 H = q.Quu;
    H.diagonal().array() += mu;
    BoxQpResult<nu> qp;
    solve_box_qp<nu>(H, q.Qu, lo, hi, Vec4::Zero(), BoxQpSettings{}, qp);
    ASSERT_TRUE(qp.ok());
    const Vec4 k = qp.x;

    Eigen::Matrix<double, nu, nx> K;
    Vec8 Vx;
    Mat8 Vxx;
    ilqr_detail::gain_and_value<D>(q, k, qp, mu, K, Vx, Vxx);

    // The dense forms, from the free set by index.
    std::vector<int> free;
    for (int i = 0; i < nu; ++i)
      if (qp.free[i] == 1.0) free.push_back(i);
    const int nf = static_cast<int>(free.size());
    Eigen::Matrix<double, nu, nx> K_expected = Eigen::Matrix<double, nu, nx>::Zero();
    if (nf > 0) {
      Eigen::MatrixXd Hf(nf, nf), Qf(nf, nx);
      for (int a = 0; a < nf; ++a) {
        for (int b = 0; b < nf; ++b) Hf(a, b) = H(free[a], free[b]);
        Qf.row(a) = q.Qux.row(free[a]);
      }
      const Eigen::MatrixXd Kf = -Hf.partialPivLu().solve(Qf);
      for (int a = 0; a < nf; ++a) K_expected.row(free[a]) = Kf.row(a);
    }
    const Vec8 Vx_expected = q.Qx + K_expected.transpose() * q.Quu * k + K_expected.transpose() * q.Qu +
                             q.Qux.transpose() * k;
    Mat8 Vxx_expected = q.Qxx + K_expected.transpose() * q.Quu * K_expected + K_expected.transpose() * q.Qux +
                        q.Qux.transpose() * K_expected;
    Vxx_expected = (0.5 * (Vxx_expected + Vxx_expected.transpose())).eval();

    const double scale = 1.0 + Vxx_expected.cwiseAbs().maxCoeff();
    EXPECT_LT((K - K_expected).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + K_expected.cwiseAbs().maxCoeff())) << trial;
    EXPECT_LT((Vx - Vx_expected).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + Vx_expected.cwiseAbs().maxCoeff())) << trial;
    EXPECT_LT((Vxx - Vxx_expected).cwiseAbs().maxCoeff(), 1e-9 * scale) << trial;
    EXPECT_EQ(Vxx, Vxx.transpose()) << trial;  // symmetric bit for bit
    for (int i = 0; i < nu; ++i) {
      if (qp.free[i] == 0.0) {
        EXPECT_EQ(K.row(i), (Eigen::Matrix<double, 1, nx>::Zero())) << trial;
      }
    }
    if (nf < nu) ++clamped_nodes;
    if (mu > 0.0) ++damped_nodes;
  }
  // Both simplifications of the update were exercised: clamped rows, and damping.
  EXPECT_GT(clamped_nodes, 100);
  EXPECT_GT(damped_nodes, 100);
}

}  // namespace
}  // namespace bc
