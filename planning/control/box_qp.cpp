#include "planning/control/box_qp.hpp"

#include <cmath>

namespace bc {

namespace {

using Mask = Eigen::Matrix<double, 4, 1>;

// Clamped: at a bound with the gradient pushing out of the box. Bounds are compared exactly: a
// coordinate on a bound got there by cwiseMax/cwiseMin, which return the bound itself.
Mask free_mask(const Vec4& x, const Vec4& grad, const Vec4& lower, const Vec4& upper) {
  Mask f;
  for (int i = 0; i < 4; ++i) {
    const bool clamped = (x[i] == lower[i] && grad[i] > 0.0) || (x[i] == upper[i] && grad[i] < 0.0);
    f[i] = clamped ? 0.0 : 1.0;
  }
  return f;
}

// H on the free dimensions, the identity on the clamped ones: its inverse is H_ff^{-1} on the free
// block and the identity on the clamped one; the caller zeroes the latter.
bool invert_free(const Mat4& H, const Mask& f, Mat4& inverse) {
  // All free, the common case (about 95% of the nodes of an episode): the masks multiply by one and
  // add zero, so H itself gives the same bits without them.
  if (f.isOnes(0.0)) return cholesky_inverse(H, inverse);
  Mat4 Hm = H.cwiseProduct(f * f.transpose());
  Hm.diagonal() += Vec4::Ones() - f;
  if (!cholesky_inverse(Hm, inverse)) return false;
  inverse = inverse.cwiseProduct(f * f.transpose()).eval();
  return true;
}

}  // namespace

bool cholesky_inverse(const Mat4& H, Mat4& out) {
  // H = L L^T, then H^{-1} = L^{-T} L^{-1}. Written out on scalars, in the order of the textbook loops
  //   L(j, j) = sqrt(H(j, j) - sum_{k<j} L(j, k)^2),  L(i, j) = (H(i, j) - sum_{k<j} L(i, k) L(j, k)) / L(j, j),
  //   Li(j, j) = 1 / L(j, j),  Li(i, j) = -(sum_{k=j}^{i-1} L(i, k) Li(k, j)) / L(i, i),
  // every sum taken from k = 0 (resp. j) upwards: the compiler keeps them in registers, which cuts
  // the sqrt-divide chain that bounds the backward pass by a fifth (docs/benchmarks.md).
  const double d0 = H(0, 0);
  if (!(d0 > 0.0)) return false;  // also catches NaN
  const double l00 = std::sqrt(d0);
  const double l10 = H(1, 0) / l00, l20 = H(2, 0) / l00, l30 = H(3, 0) / l00;
  double d1 = H(1, 1);
  d1 -= l10 * l10;
  if (!(d1 > 0.0)) return false;
  const double l11 = std::sqrt(d1);
  double v21 = H(2, 1);
  v21 -= l20 * l10;
  double v31 = H(3, 1);
  v31 -= l30 * l10;
  const double l21 = v21 / l11, l31 = v31 / l11;
  double d2 = H(2, 2);
  d2 -= l20 * l20;
  d2 -= l21 * l21;
  if (!(d2 > 0.0)) return false;
  const double l22 = std::sqrt(d2);
  double v32 = H(3, 2);
  v32 -= l30 * l20;
  v32 -= l31 * l21;
  const double l32 = v32 / l22;
  double d3 = H(3, 3);
  d3 -= l30 * l30;
  d3 -= l31 * l31;
  d3 -= l32 * l32;
  if (!(d3 > 0.0)) return false;
  const double l33 = std::sqrt(d3);

  const double i00 = 1.0 / l00, i11 = 1.0 / l11, i22 = 1.0 / l22, i33 = 1.0 / l33;
  double v = 0.0;
  v -= l10 * i00;
  const double i10 = v / l11;
  v = 0.0;
  v -= l20 * i00;
  v -= l21 * i10;
  const double i20 = v / l22;
  v = 0.0;
  v -= l30 * i00;
  v -= l31 * i10;
  v -= l32 * i20;
  const double i30 = v / l33;
  v = 0.0;
  v -= l21 * i11;
  const double i21 = v / l22;
  v = 0.0;
  v -= l31 * i11;
  v -= l32 * i21;
  const double i31 = v / l33;
  v = 0.0;
  v -= l32 * i22;
  const double i32 = v / l33;

  Mat4 Li;  // L^{-1}, lower triangular
  Li << i00, 0.0, 0.0, 0.0,
        i10, i11, 0.0, 0.0,
        i20, i21, i22, 0.0,
        i30, i31, i32, i33;
  out.noalias() = Li.transpose().lazyProduct(Li);
  return true;
}

void solve_box_qp(const Mat4& H, const Vec4& g, const Vec4& lower, const Vec4& upper, const Vec4& x0,
                  const BoxQpSettings& settings, BoxQpResult& out) {
  // Most nodes of a solve have the unconstrained minimiser -H^{-1} g inside the box: it is then the
  // box's minimiser too, found with one factorisation and no search (H positive definite).
  if (cholesky_inverse(H, out.free_inverse)) {
    const Vec4 newton = -(out.free_inverse * g);
    if ((newton.array() >= lower.array()).all() && (newton.array() <= upper.array()).all()) {
      out.x = newton;
      out.free = Mask::Ones();
      out.iterations = 1;
      out.status = BoxQpStatus::kConverged;
      return;
    }
  }
  const auto objective = [&](const Vec4& v) { return v.dot(g) + 0.5 * v.dot(H * v); };
  Vec4 x = x0.cwiseMax(lower).cwiseMin(upper);
  double value = objective(x);
  double old_value = value;
  Mask factored_free = Mask::Constant(-1.0);  // no factor yet
  out.status = BoxQpStatus::kIterationLimit;
  out.iterations = 0;

  for (int iter = 0; iter < settings.max_iterations; ++iter) {
    if (iter > 0 && old_value - value < settings.min_relative_improvement * std::abs(old_value)) {
      out.status = BoxQpStatus::kConverged;
      break;
    }
    old_value = value;
    const Vec4 grad = g + H * x;
    const Mask f = free_mask(x, grad, lower, upper);
    if (f.isZero(0.0)) {
      out.status = BoxQpStatus::kConverged;
      break;
    }
    if (f != factored_free) {
      if (!invert_free(H, f, out.free_inverse)) {
        out.status = BoxQpStatus::kNotPositiveDefinite;
        out.x = x;
        return;
      }
      factored_free = f;
    }
    if (grad.cwiseProduct(f).norm() < settings.min_gradient) {
      out.status = BoxQpStatus::kConverged;
      break;
    }
    // Newton step on the free dimensions with the clamped ones held at their bounds.
    const Vec4 x_clamped = x.cwiseProduct(Mask::Ones() - f);
    const Vec4 g_clamped = g + H * x_clamped;
    const Vec4 search = -out.free_inverse * g_clamped - x.cwiseProduct(f);
    const double sdotg = search.dot(grad);
    if (sdotg >= 0.0) {  // no descent left along the free dimensions: numerically at the optimum
      out.status = BoxQpStatus::kConverged;
      break;
    }
    double step = 1.0;
    Vec4 candidate = (x + step * search).cwiseMax(lower).cwiseMin(upper);
    double candidate_value = objective(candidate);
    bool found = true;
    while ((candidate_value - value) / (step * sdotg) < settings.armijo) {
      step *= settings.step_decrease;
      if (step < settings.min_step) {
        found = false;
        break;
      }
      candidate = (x + step * search).cwiseMax(lower).cwiseMin(upper);
      candidate_value = objective(candidate);
    }
    if (!found) {
      out.status = BoxQpStatus::kLineSearchFailed;
      break;
    }
    x = candidate;
    value = candidate_value;
    ++out.iterations;
  }

  out.x = x;
  // The feedback gain needs the inverse on the free set of the final point.
  const Mask f = free_mask(x, g + H * x, lower, upper);
  out.free = f;
  if (f != factored_free && !invert_free(H, f, out.free_inverse)) out.status = BoxQpStatus::kNotPositiveDefinite;
}

}  // namespace bc
