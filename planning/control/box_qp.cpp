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
  Mat4 Hm = H.cwiseProduct(f * f.transpose());
  Hm.diagonal() += Vec4::Ones() - f;
  if (!cholesky_inverse(Hm, inverse)) return false;
  inverse = inverse.cwiseProduct(f * f.transpose()).eval();
  return true;
}

}  // namespace

bool cholesky_inverse(const Mat4& H, Mat4& out) {
  // H = L L^T, then H^{-1} = L^{-T} L^{-1}.
  Mat4 L = Mat4::Zero();
  for (int j = 0; j < 4; ++j) {
    double d = H(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > 0.0)) return false;  // also catches NaN
    const double ljj = std::sqrt(d);
    L(j, j) = ljj;
    for (int i = j + 1; i < 4; ++i) {
      double v = H(i, j);
      for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
      L(i, j) = v / ljj;
    }
  }
  Mat4 Li = Mat4::Zero();  // L^{-1}, lower triangular
  for (int j = 0; j < 4; ++j) {
    Li(j, j) = 1.0 / L(j, j);
    for (int i = j + 1; i < 4; ++i) {
      double v = 0.0;
      for (int k = j; k < i; ++k) v -= L(i, k) * Li(k, j);
      Li(i, j) = v / L(i, i);
    }
  }
  out.noalias() = Li.transpose().lazyProduct(Li);
  return true;
}

void solve_box_qp(const Mat4& H, const Vec4& g, const Vec4& lower, const Vec4& upper, const Vec4& x0,
                  const BoxQpSettings& settings, BoxQpResult& out) {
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
