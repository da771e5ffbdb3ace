// The box-QP of the backward pass for every control size a robot may have: solve_box_qp<N> against
// a brute-force enumeration of the 3^N active sets and the KKT conditions, and H that is not
// positive definite.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "planning/control/box_qp.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

template <int N>
using Vector = Eigen::Matrix<double, N, 1>;
template <int N>
using Matrix = Eigen::Matrix<double, N, N>;

template <int N>
double objective(const Matrix<N>& H, const Vector<N>& g, const Vector<N>& x) {
  return g.dot(x) + 0.5 * x.dot(H * x);
}

// The exact minimiser of a strictly convex box-QP: each coordinate free, at its lower or at its upper
// bound (3^N assignments); the free block solved with the others held, and the feasible candidate of
// least value kept. The minimiser is unique and one of them.
template <int N>
Vector<N> brute_force(const Matrix<N>& H, const Vector<N>& g, const Vector<N>& lo, const Vector<N>& hi) {
  int assignments = 1;
  for (int i = 0; i < N; ++i) assignments *= 3;
  double best = std::numeric_limits<double>::infinity();
  Vector<N> best_x = Vector<N>::Zero();
  for (int code = 0; code < assignments; ++code) {
    int c = code;
    int state[N];
    for (int i = 0; i < N; ++i, c /= 3) state[i] = c % 3;  // 0 free, 1 lower, 2 upper
    Vector<N> x = Vector<N>::Zero();
    std::vector<int> free;
    for (int i = 0; i < N; ++i) {
      if (state[i] == 1) x[i] = lo[i];
      if (state[i] == 2) x[i] = hi[i];
      if (state[i] == 0) free.push_back(i);
    }
    const int nf = static_cast<int>(free.size());
    if (nf > 0) {
      Eigen::MatrixXd Hf(nf, nf);
      Eigen::VectorXd rhs(nf);
      for (int a = 0; a < nf; ++a) {
        rhs[a] = -g[free[a]];
        for (int i = 0; i < N; ++i)
          if (state[i] != 0) rhs[a] -= H(free[a], i) * x[i];
        for (int b = 0; b < nf; ++b) Hf(a, b) = H(free[a], free[b]);
      }
      const Eigen::VectorXd xf = Hf.ldlt().solve(rhs);
      for (int a = 0; a < nf; ++a) x[free[a]] = xf[a];
    }
    bool feasible = true;
    for (int i = 0; i < N; ++i) feasible = feasible && x[i] >= lo[i] - 1e-12 && x[i] <= hi[i] + 1e-12;
    if (feasible && objective<N>(H, g, x) < best) {
      best = objective<N>(H, g, x);
      best_x = x;
    }
  }
  return best_x;
}

template <int N>
Matrix<N> random_spd(Rng& rng) {
  Matrix<N> M;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) M(i, j) = rng.uniform(-1.0, 1.0);
  return M * M.transpose() + 0.05 * Matrix<N>::Identity();
}

struct Counts {
  int clamped = 0;   // problems whose solution has at least one coordinate on a bound
  int all_free = 0;  // problems whose solution is the unconstrained Newton point
};

// Random strictly convex problems (boxes that may or may not hold 0, warm starts inside and
// outside) against the brute force, the KKT conditions, the free mask and the free-block inverse.
template <int N>
void check_random_problems(std::uint64_t seed, int trials, Counts& counts) {
  Rng rng(seed);
  for (int trial = 0; trial < trials; ++trial) {
    SCOPED_TRACE("N = " + std::to_string(N) + ", trial " + std::to_string(trial));
    const Matrix<N> H = random_spd<N>(rng);
    Vector<N> g, lo, hi, x0;
    for (int i = 0; i < N; ++i) g[i] = rng.uniform(-3.0, 3.0);
    // One problem in four has a box around the unconstrained minimiser (the solver's shortcut);
    // the others a box anywhere near the origin, which mostly clamps.
    const bool around_newton = trial % 4 == 0;
    const Vector<N> newton = H.ldlt().solve(-g);
    for (int i = 0; i < N; ++i) {
      const double half = around_newton ? rng.uniform(0.5, 1.5) : rng.uniform(0.05, 1.2);
      const double centre = around_newton ? newton[i] + rng.uniform(-0.5, 0.5) * half : rng.uniform(-0.8, 0.8);
      lo[i] = centre - half;
      hi[i] = centre + half;
      x0[i] = rng.uniform(-2.0, 2.0);
    }
    BoxQpResult<N> r;
    solve_box_qp<N>(H, g, lo, hi, x0, BoxQpSettings{}, r);
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE(r.status == BoxQpStatus::kConverged) << static_cast<int>(r.status);

    const Vector<N> expected = brute_force<N>(H, g, lo, hi);
    const double scale = 1.0 + expected.cwiseAbs().maxCoeff();
    EXPECT_LT((r.x - expected).cwiseAbs().maxCoeff(), 1e-8 * scale) << "x = " << r.x.transpose()
                                                                     << "\nbrute force = " << expected.transpose();
    EXPECT_LE(objective<N>(H, g, r.x), objective<N>(H, g, expected) + 1e-10 * (1.0 + std::abs(objective<N>(H, g, expected))));

    // KKT: feasible; the gradient is zero on the free coordinates and points out of the box on the
    // clamped ones; the mask says which are which.
    const Vector<N> grad = g + H * r.x;
    const double gtol = 1e-7 * (1.0 + g.cwiseAbs().maxCoeff());
    std::vector<int> free;
    bool any_clamped = false;
    for (int i = 0; i < N; ++i) {
      EXPECT_GE(r.x[i], lo[i]);
      EXPECT_LE(r.x[i], hi[i]);
      const bool at_lower = r.x[i] == lo[i], at_upper = r.x[i] == hi[i];
      if (at_lower) {
        EXPECT_GE(grad[i], -gtol) << "coordinate " << i << " at its lower bound";
      }
      if (at_upper) {
        EXPECT_LE(grad[i], gtol) << "coordinate " << i << " at its upper bound";
      }
      if (!at_lower && !at_upper) {
        EXPECT_LT(std::abs(grad[i]), gtol) << "free coordinate " << i;
      }
      const bool clamped = (at_lower && grad[i] > 0.0) || (at_upper && grad[i] < 0.0);
      EXPECT_EQ(r.free[i], clamped ? 0.0 : 1.0) << "coordinate " << i;
      if (clamped) {
        any_clamped = true;
      } else {
        free.push_back(i);
      }
    }
    // free_inverse(), from the factor: H_ff^{-1} on the free block (the feedback gain's), zero elsewhere.
    const int nf = static_cast<int>(free.size());
    if (nf > 0) {
      Eigen::MatrixXd Hf(nf, nf);
      for (int a = 0; a < nf; ++a)
        for (int b = 0; b < nf; ++b) Hf(a, b) = H(free[a], free[b]);
      const Eigen::MatrixXd inv = Hf.inverse();
      for (int a = 0; a < nf; ++a)
        for (int b = 0; b < nf; ++b)
          EXPECT_NEAR(r.free_inverse()(free[a], free[b]), inv(a, b), 1e-9 * (1.0 + inv.cwiseAbs().maxCoeff()));
    }
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j)
        if (r.free[i] == 0.0 || r.free[j] == 0.0) {
          EXPECT_EQ(r.free_inverse()(i, j), 0.0) << i << ", " << j;
        }
    if (any_clamped) {
      ++counts.clamped;
    } else {
      ++counts.all_free;
    }
  }
}

template <int N>
void expect_exercised(const Counts& c, int trials) {
  // Both branches ran: the boxes around the Newton point leave it free, most others clamp.
  EXPECT_GE(c.all_free, trials / 4) << "N = " << N;
  EXPECT_GT(c.clamped, trials / 3) << "N = " << N;
}

TEST(BoxQpSizes, OneControlMatchesBruteForceAndKkt) {
  Counts c;
  check_random_problems<1>(101, 400, c);
  expect_exercised<1>(c, 400);
}

TEST(BoxQpSizes, TwoControlsMatchBruteForceAndKkt) {
  Counts c;
  check_random_problems<2>(102, 400, c);
  expect_exercised<2>(c, 400);
}

TEST(BoxQpSizes, ThreeControlsMatchBruteForceAndKkt) {
  Counts c;
  check_random_problems<3>(103, 300, c);
  expect_exercised<3>(c, 300);
}

TEST(BoxQpSizes, FourControlsMatchBruteForceAndKkt) {
  Counts c;
  check_random_problems<4>(104, 300, c);
  expect_exercised<4>(c, 300);
}

TEST(BoxQpSizes, FiveControlsMatchBruteForceAndKkt) {
  Counts c;
  check_random_problems<5>(105, 200, c);
  expect_exercised<5>(c, 200);
}

TEST(BoxQpSizes, SixControlsMatchBruteForceAndKkt) {
  Counts c;
  check_random_problems<6>(106, 200, c);
  expect_exercised<6>(c, 200);
}

TEST(BoxQpSizes, ThreeControlsReportAnHessianThatIsNotPositiveDefinite) {
  // An indefinite H (eigenvalues 1, -1, 2 in a rotated basis) with the start inside the box: every
  // coordinate is free, so H_ff = H cannot be factored.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
  const Eigen::Matrix3d H = R * Eigen::Vector3d(1.0, -1.0, 2.0).asDiagonal() * R.transpose();
  const Eigen::Vector3d g(0.3, -0.2, 0.5);
  BoxQpResult<3> r;
  solve_box_qp<3>(H, g, Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0), Eigen::Vector3d::Zero(),
                  BoxQpSettings{}, r);
  EXPECT_EQ(r.status, BoxQpStatus::kNotPositiveDefinite);
  EXPECT_FALSE(r.ok());

  // Singular (an eigenvalue of 0) and NaN are refused alike.
  const Eigen::Matrix3d singular = R * Eigen::Vector3d(1.0, 0.0, 2.0).asDiagonal() * R.transpose();
  Eigen::Matrix3d with_nan = Eigen::Matrix3d::Identity();
  with_nan(0, 0) = std::numeric_limits<double>::quiet_NaN();
  for (const Eigen::Matrix3d& bad : {H, singular, with_nan}) {
    EXPECT_FALSE(Ldlt<3>().factor(bad));
    BoxQpResult<3> rb;
    solve_box_qp<3>(bad, g, Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0), Eigen::Vector3d::Zero(),
                    BoxQpSettings{}, rb);
    EXPECT_FALSE(rb.ok());
  }
}

TEST(BoxQpSizes, ThreeControlsNeedOnlyTheFreeBlockPositiveDefinite) {
  // Negative curvature along a coordinate the start holds clamped (at its lower bound, the gradient
  // 1 - (-1)(-1) = 2 pushing out): the free block diag(1, 1) is positive definite and the problem
  // is solved. Along that coordinate g x - x^2 / 2 on [-1, 1] is least at -1 (-1.5 against 0.5).
  const Eigen::Matrix3d H = Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
  const Eigen::Vector3d g(0.5, -0.5, 1.0);
  BoxQpResult<3> r;
  solve_box_qp<3>(H, g, Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0), Eigen::Vector3d(0.0, 0.0, -1.0),
                  BoxQpSettings{}, r);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.x[0], -0.5, 1e-12);
  EXPECT_NEAR(r.x[1], 0.5, 1e-12);
  EXPECT_EQ(r.x[2], -1.0);
  EXPECT_EQ(r.free, Eigen::Vector3d(1.0, 1.0, 0.0));
}

}  // namespace
}  // namespace bc
