// The backward pass's L D L^T factor (planning/control/ldlt.hpp) against a hand-worked factor, the
// product L D L^T itself, Eigen's inverse, and the matrices it must refuse.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "planning/control/ldlt.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

template <int N>
Eigen::Matrix<double, N, N> random_spd(Rng& rng) {
  Eigen::Matrix<double, N, N> M;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) M(i, j) = rng.uniform(-1.0, 1.0);
  return M * M.transpose() + 0.05 * Eigen::Matrix<double, N, N>::Identity();
}

TEST(Ldlt, TwoByTwoIsTheHandWorkedFactor) {
  // [4 2; 2 3] = [1 0; 1/2 1] diag(4, 2) [1 1/2; 0 1].
  Eigen::Matrix2d H;
  H << 4.0, 2.0, 2.0, 3.0;
  Ldlt<2> f;
  ASSERT_TRUE(f.factor(H));
  EXPECT_EQ(f.d, Eigen::Vector2d(4.0, 2.0));
  EXPECT_EQ(f.L(1, 0), 0.5);
  EXPECT_EQ(f.inv_d, Eigen::Vector2d(0.25, 0.5));
  // H^{-1} = [3 -2; -2 4] / 8.
  Eigen::Matrix2d inverse;
  inverse << 3.0, -2.0, -2.0, 4.0;
  inverse /= 8.0;
  EXPECT_LT((f.inverse() - inverse).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((f.solve(Eigen::Vector2d(1.0, 1.0)) - Eigen::Vector2d(0.125, 0.25)).cwiseAbs().maxCoeff(), 1e-15);
}

template <int N>
void check_random(std::uint64_t seed) {
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;
  Rng rng(seed);
  for (int trial = 0; trial < 200; ++trial) {
    const Matrix H = random_spd<N>(rng);
    Ldlt<N> f;
    ASSERT_TRUE(f.factor(H)) << "trial " << trial;
    // The factor multiplies back to H, with a unit lower triangle and positive pivots.
    const Matrix L = f.L.template triangularView<Eigen::UnitLower>();
    const Matrix product = L * f.d.asDiagonal() * L.transpose();
    const double scale = H.cwiseAbs().maxCoeff();
    EXPECT_LT((product - H).cwiseAbs().maxCoeff(), 1e-13 * scale) << "trial " << trial;
    EXPECT_TRUE((f.d.array() > 0.0).all());
    EXPECT_LT((f.d.cwiseProduct(f.inv_d) - Vector::Ones()).cwiseAbs().maxCoeff(), 1e-15);
    // Its solves are H^{-1}, by Eigen's LU.
    const Matrix inverse = H.inverse();
    const double iscale = inverse.cwiseAbs().maxCoeff();
    EXPECT_LT((f.inverse() - inverse).cwiseAbs().maxCoeff(), 1e-10 * iscale) << "trial " << trial;
    Vector b;
    for (int i = 0; i < N; ++i) b[i] = rng.uniform(-2.0, 2.0);
    EXPECT_LT((f.solve(b) - inverse * b).cwiseAbs().maxCoeff(), 1e-10 * iscale * (1.0 + b.cwiseAbs().maxCoeff()));
    // The three steps on a block of right-hand sides, in the transposed layout, solve each row.
    Eigen::Matrix<double, 3, N> bt;
    for (int r = 0; r < 3; ++r)
      for (int i = 0; i < N; ++i) bt(r, i) = rng.uniform(-2.0, 2.0);
    Eigen::Matrix<double, 3, N> xt = bt;
    f.forward(xt);
    f.scale(xt);
    f.backward(xt);
    EXPECT_LT((xt.transpose() - inverse * bt.transpose()).cwiseAbs().maxCoeff(), 1e-9 * iscale);
  }
}

TEST(Ldlt, RandomFactorsMultiplyBackAndSolve) {
  check_random<1>(1);
  check_random<2>(2);
  check_random<3>(3);
  check_random<4>(4);
  check_random<6>(6);
}

TEST(Ldlt, RefusesIndefiniteSingularAndNan) {
  Eigen::Matrix4d indefinite = Eigen::Matrix4d::Identity();
  indefinite(2, 2) = -0.5;
  Eigen::Matrix4d singular = Eigen::Matrix4d::Identity();
  singular(3, 3) = 0.0;
  // Positive diagonal, yet indefinite: the second pivot is 1 - 2^2 / 1 = -3.
  Eigen::Matrix4d coupled = Eigen::Matrix4d::Identity();
  coupled(0, 1) = coupled(1, 0) = 2.0;
  Eigen::Matrix4d nan = Eigen::Matrix4d::Identity();
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  Eigen::Matrix4d nan_off = Eigen::Matrix4d::Identity();
  nan_off(3, 0) = std::numeric_limits<double>::quiet_NaN();
  for (const Eigen::Matrix4d& H : {indefinite, singular, coupled, nan, nan_off}) {
    EXPECT_FALSE(Ldlt<4>().factor(H)) << H;
  }
}

}  // namespace
}  // namespace bc
