// The per-node box-QP of the control-limited backward pass against a brute-force enumeration of
// active sets, the KKT conditions and closed forms.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "planning/control/box_qp.hpp"
#include "planning/model/types.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

double objective(const Mat4& H, const Vec4& g, const Vec4& x) { return g.dot(x) + 0.5 * x.dot(H * x); }

// The exact minimiser by enumerating all 3^4 assignments of each coordinate to {free, lower,
// upper}: solve the free block with the others fixed, keep the feasible candidate of least value.
// For a strictly convex QP the minimiser is unique and is one of these candidates.
Vec4 brute_force(const Mat4& H, const Vec4& g, const Vec4& lo, const Vec4& hi) {
  double best = std::numeric_limits<double>::infinity();
  Vec4 best_x = Vec4::Zero();
  for (int code = 0; code < 81; ++code) {
    int c = code;
    int state[4];
    for (int i = 0; i < 4; ++i, c /= 3) state[i] = c % 3;  // 0 free, 1 lower, 2 upper
    Vec4 x = Vec4::Zero();
    std::vector<int> free;
    for (int i = 0; i < 4; ++i) {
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
        for (int i = 0; i < 4; ++i)
          if (state[i] != 0) rhs[a] -= H(free[a], i) * x[i];
        for (int b = 0; b < nf; ++b) Hf(a, b) = H(free[a], free[b]);
      }
      const Eigen::VectorXd xf = Hf.ldlt().solve(rhs);
      for (int a = 0; a < nf; ++a) x[free[a]] = xf[a];
    }
    bool feasible = true;
    for (int i = 0; i < 4; ++i) feasible = feasible && x[i] >= lo[i] - 1e-12 && x[i] <= hi[i] + 1e-12;
    if (feasible && objective(H, g, x) < best) {
      best = objective(H, g, x);
      best_x = x;
    }
  }
  return best_x;
}

Mat4 random_spd(Rng& rng) {
  Mat4 M;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) M(i, j) = rng.uniform(-1.0, 1.0);
  return M * M.transpose() + 0.05 * Mat4::Identity();
}

// A random strictly convex box QP: g in [-3, 3], the box around 0 within [-1, 1], and a warm start
// in [-x0_range, x0_range] (outside the box too: it is projected first).
struct RandomBoxQp {
  Mat4 H;
  Vec4 g, lo, hi, x0;
};
RandomBoxQp random_box_qp(Rng& rng, double x0_range) {
  RandomBoxQp q;
  q.H = random_spd(rng);
  for (int i = 0; i < 4; ++i) {
    q.g[i] = rng.uniform(-3.0, 3.0);
    q.lo[i] = rng.uniform(-1.0, 0.0);
    q.hi[i] = rng.uniform(0.0, 1.0);
    q.x0[i] = rng.uniform(-x0_range, x0_range);
  }
  return q;
}

TEST(BoxQp, FarBoundsGiveTheNewtonStep) {
  Rng rng(11);
  const Mat4 H = random_spd(rng);
  const Vec4 g(0.3, -1.2, 0.7, 2.0);
  BoxQpResult<4> r;
  solve_box_qp<4>(H, g, Vec4::Constant(-1e6), Vec4::Constant(1e6), Vec4::Zero(), BoxQpSettings{}, r);
  ASSERT_TRUE(r.ok());
  const Vec4 newton = -H.inverse() * g;
  EXPECT_LT((r.x - newton).norm(), 1e-10 * (1.0 + newton.norm()));
  EXPECT_EQ(r.free, Vec4::Ones());
  EXPECT_LT((r.free_inverse() - H.inverse()).norm(), 1e-9 * H.inverse().norm());
}

TEST(BoxQp, RandomProblemsMatchBruteForceAndKkt) {
  Rng rng(2024);
  int with_clamps = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const auto [H, g, lo, hi, x0] = random_box_qp(rng, 2.0);
    BoxQpResult<4> r;
    solve_box_qp<4>(H, g, lo, hi, x0, BoxQpSettings{}, r);
    ASSERT_TRUE(r.ok()) << "trial " << trial;
    const Vec4 expected = brute_force(H, g, lo, hi);
    EXPECT_LT((r.x - expected).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    // Feasible, and KKT: zero gradient on the free coordinates, pointing out of the box on the
    // clamped ones.
    const Vec4 grad = g + H * r.x;
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(r.x[i], lo[i]);
      EXPECT_LE(r.x[i], hi[i]);
      if (r.free[i] == 1.0) {
        EXPECT_NEAR(grad[i], 0.0, 1e-8) << "trial " << trial << " dim " << i;
      } else {
        EXPECT_TRUE((r.x[i] == lo[i] && grad[i] > 0.0) || (r.x[i] == hi[i] && grad[i] < 0.0))
            << "trial " << trial << " dim " << i;
      }
    }
    if (r.free.sum() < 4.0) ++with_clamps;
    // The padded inverse is H_ff^{-1} on the free block and zero elsewhere.
    std::vector<int> free;
    for (int i = 0; i < 4; ++i)
      if (r.free[i] == 1.0) free.push_back(i);
    const int nf = static_cast<int>(free.size());
    Mat4 expected_inverse = Mat4::Zero();
    if (nf > 0) {
      Eigen::MatrixXd Hf(nf, nf);
      for (int a = 0; a < nf; ++a)
        for (int b = 0; b < nf; ++b) Hf(a, b) = H(free[a], free[b]);
      const Eigen::MatrixXd inv = Hf.inverse();
      for (int a = 0; a < nf; ++a)
        for (int b = 0; b < nf; ++b) expected_inverse(free[a], free[b]) = inv(a, b);
    }
    EXPECT_LT((r.free_inverse() - expected_inverse).norm(), 1e-8 * (1.0 + expected_inverse.norm()));
  }
  EXPECT_GT(with_clamps, 150);  // the bounds were active in most trials, so the test bites
}

// The nodes off the fast path go through the active set method; with active_set_rounds = 0 the same
// problems go through projected Newton alone. Both must reach the brute-force minimiser, and a cap
// of one round, which leaves the active set unfinished where it needs more, must fall back to
// projected Newton and reach it too.
TEST(BoxQp, ActiveSetAndProjectedNewtonReachTheSameMinimiser) {
  Rng rng(77);
  BoxQpSettings active, newton_only, one_round;
  newton_only.active_set_rounds = 0;
  one_round.active_set_rounds = 1;
  int off_fast_path = 0, several_rounds = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const auto [H, g, lo, hi, x0] = random_box_qp(rng, 1.0);
    const Vec4 newton = -H.inverse() * g;
    if ((newton.array() >= lo.array()).all() && (newton.array() <= hi.array()).all()) continue;
    ++off_fast_path;
    const Vec4 expected = brute_force(H, g, lo, hi);
    BoxQpResult<4> a, p, c;
    solve_box_qp<4>(H, g, lo, hi, x0, active, a);
    solve_box_qp<4>(H, g, lo, hi, x0, newton_only, p);
    solve_box_qp<4>(H, g, lo, hi, x0, one_round, c);
    ASSERT_TRUE(a.ok() && p.ok() && c.ok()) << "trial " << trial;
    EXPECT_LT((a.x - expected).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_LT((p.x - expected).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    EXPECT_LT((c.x - expected).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    EXPECT_EQ(a.free, p.free) << "trial " << trial;
    EXPECT_EQ(a.free, c.free) << "trial " << trial;
    EXPECT_LT((a.free_inverse() - p.free_inverse()).norm(), 1e-8 * (1.0 + p.free_inverse().norm()));
    EXPECT_LE(a.iterations, active.active_set_rounds) << "trial " << trial;
    if (a.iterations > 1) ++several_rounds;
  }
  EXPECT_GT(off_fast_path, 200);
  EXPECT_GT(several_rounds, 20);  // the one-round cap fell back to projected Newton this often
}

// A hand-worked case: H = I, so each coordinate is its own problem, min 0.5 x^2 + g x on [lo, hi],
// solved by x = clamp(-g). The active set ends in one round at the clamped Newton point.
TEST(BoxQp, DiagonalProblemEndsInOneRoundAtTheClampedNewtonPoint) {
  const Vec4 g(2.0, -3.0, 0.25, -0.5);
  const Vec4 lo = Vec4::Constant(-1.0), hi = Vec4::Constant(1.0);
  BoxQpResult<4> r;
  solve_box_qp<4>(Mat4::Identity(), g, lo, hi, Vec4::Zero(), BoxQpSettings{}, r);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.x, Vec4(-1.0, 1.0, -0.25, 0.5));
  EXPECT_EQ(r.free, Vec4(0.0, 0.0, 1.0, 1.0));
  EXPECT_EQ(r.iterations, 1);
}

TEST(BoxQp, IndefiniteFreeBlockIsReported) {
  Mat4 H = Mat4::Identity();
  H(1, 1) = -1.0;
  BoxQpResult<4> r;
  solve_box_qp<4>(H, Vec4(1, 1, 1, 1), Vec4::Constant(-10), Vec4::Constant(10), Vec4::Zero(), BoxQpSettings{}, r);
  EXPECT_EQ(r.status, BoxQpStatus::kNotPositiveDefinite);
  EXPECT_FALSE(r.ok());
}

}  // namespace
}  // namespace bc
