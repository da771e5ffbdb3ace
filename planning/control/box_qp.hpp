#pragma once
// The box-constrained QP at each node of the control-limited backward pass (Tassa, Mansard and
// Todorov, "Control-Limited Differential Dynamic Programming", ICRA 2014, Algorithm 1):
//   min_x 0.5 x^T H x + g^T x   s.t.  lower <= x <= upper
// Three ways in, cheapest first:
// - the unconstrained Newton step, when it lies inside the box (most nodes);
// - else, with H positive definite, a primal-dual active set method from that step (Hintermueller,
//   Ito and Kunisch, SIAM J. Optim. 13(3), 2002): clamp the coordinates it leaves the box by, solve the
//   rest exactly, release a clamped coordinate whose gradient points into the box, clamp a free one
//   that leaves it, until nothing changes (the KKT point, so the unique minimiser);
// - else, or if the active set keeps changing, the projected Newton method of Tassa et al.: Newton
//   steps on the free dimensions, a projected Armijo line search, and the clamped set recomputed from
//   the gradient at every iteration, from the warm start.
// Any fixed size N (the robot's control size). The free subspace is solved through an L D L^T factor
// (ldlt.hpp) of H with the clamped rows and columns replaced by the identity; the result keeps that
// factor, from which the backward pass takes its feedback gain. Nothing is allocated and no dynamic
// sizes appear.
#include <Eigen/Core>
#include <cmath>

#include "planning/control/ldlt.hpp"

namespace bc {

struct BoxQpSettings {
  // Rounds of the active set method before it gives way to projected Newton; 0: projected Newton
  // only. It ends in 1-3 rounds at 97 % of the nodes it sees (docs/benchmarks.md).
  int active_set_rounds = 8;
  int max_iterations = 100;           // projected Newton iterations
  double min_gradient = 1.0e-10;      // stop when the free gradient's norm is below, units of g
  double min_relative_improvement = 1.0e-12;  // stop when the objective improves by less, relative
  double step_decrease = 0.6;         // line-search step factor
  double min_step = 1.0e-22;          // line search gives up below this step
  double armijo = 0.1;                // sufficient-decrease fraction of the line search
};

enum class BoxQpStatus {
  kConverged,           // free gradient small, or all dimensions clamped, or no more improvement
  kIterationLimit,
  kLineSearchFailed,    // no step decreased the objective; x is still feasible
  kNotPositiveDefinite, // H restricted to the free dimensions is not positive definite
};

template <int N>
struct BoxQpResult {
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  BoxQpStatus status = BoxQpStatus::kConverged;
  Vector x = Vector::Zero();
  // free[i] is 1 if dimension i is not clamped at the solution (at a bound with the gradient
  // pushing outwards), 0 if clamped.
  Vector free = Vector::Ones();
  // L D L^T of H on the free dimensions, with the identity on the clamped ones (no coupling): for
  // a right-hand side that is zero on the clamped rows, its solve is H_ff^{-1} on the free rows and
  // zero on the others, as the feedback gain K = -H_ff^{-1} Q_ux,f needs. Valid unless status is
  // kNotPositiveDefinite.
  Ldlt<N> factor;
  int iterations = 0;  // 1 for the Newton step; the active set's rounds; projected Newton's iterations
  bool ok() const { return status != BoxQpStatus::kNotPositiveDefinite; }
  // H_ff^{-1} padded with zeros on the clamped rows and columns (for checks: the solver never forms it).
  Matrix free_inverse() const { return factor.inverse().cwiseProduct(free * free.transpose()); }
};

// x0 is the warm start (clamped to the box first). lower <= upper per dimension.
template <int N>
void solve_box_qp(const Eigen::Matrix<double, N, N>& H, const Eigen::Matrix<double, N, 1>& g,
                  const Eigen::Matrix<double, N, 1>& lower, const Eigen::Matrix<double, N, 1>& upper,
                  const Eigen::Matrix<double, N, 1>& x0, const BoxQpSettings& settings, BoxQpResult<N>& out);

// ---------------------------------------------------------------------------------------------
// Implementation.

namespace box_qp_detail {

// Clamped: at a bound with the gradient pushing out of the box. Bounds are compared exactly: a
// coordinate on a bound got there by cwiseMax/cwiseMin, which return the bound itself.
template <int N>
Eigen::Matrix<double, N, 1> free_mask(const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, N, 1>& grad,
                                      const Eigen::Matrix<double, N, 1>& lower,
                                      const Eigen::Matrix<double, N, 1>& upper) {
  Eigen::Matrix<double, N, 1> f;
  for (int i = 0; i < N; ++i) {
    const bool clamped = (x[i] == lower[i] && grad[i] > 0.0) || (x[i] == upper[i] && grad[i] < 0.0);
    f[i] = clamped ? 0.0 : 1.0;
  }
  return f;
}

// Factors H on the free dimensions, the identity on the clamped ones.
template <int N>
bool factor_free(const Eigen::Matrix<double, N, N>& H, const Eigen::Matrix<double, N, 1>& f, Ldlt<N>& factor) {
  using Matrix = Eigen::Matrix<double, N, N>;
  // All free, the common case: the masks multiply by one and add zero, so H itself gives the same
  // bits without them.
  if (f.isOnes(0.0)) return factor.factor(H);
  Matrix Hm = H.cwiseProduct(f * f.transpose());
  Hm.diagonal() += Eigen::Matrix<double, N, 1>::Ones() - f;
  return factor.factor(Hm);
}

// Ends a solve at its solution x, with the gradient there: the free set of x and the factor on it,
// which the feedback gain needs (refactored unless `factored` is that set already).
template <int N>
void settle(const Eigen::Matrix<double, N, N>& H, const Eigen::Matrix<double, N, 1>& x,
            const Eigen::Matrix<double, N, 1>& grad, const Eigen::Matrix<double, N, 1>& lower,
            const Eigen::Matrix<double, N, 1>& upper, const Eigen::Matrix<double, N, 1>& factored,
            BoxQpResult<N>& out) {
  out.x = x;
  out.free = free_mask<N>(x, grad, lower, upper);
  if (out.free != factored && !factor_free<N>(H, out.free, out.factor)) out.status = BoxQpStatus::kNotPositiveDefinite;
}

// The primal-dual active set method from the unconstrained minimiser `newton` (outside the box),
// with out.factor holding the factor of all of H. True when it reached the KKT point within
// settings.active_set_rounds; out then holds the solution, its free set and the factor on it. False
// when the set still changed on the last round, or a free block was not positive definite
// (impossible for H positive definite, checked anyway); out.factor is then spent.
template <int N>
bool active_set(const Eigen::Matrix<double, N, N>& H, const Eigen::Matrix<double, N, 1>& g,
                const Eigen::Matrix<double, N, 1>& lower, const Eigen::Matrix<double, N, 1>& upper,
                const Eigen::Matrix<double, N, 1>& newton, const BoxQpSettings& settings, BoxQpResult<N>& out) {
  using Vector = Eigen::Matrix<double, N, 1>;
  // f: 1 free, 0 clamped; bound: the value a clamped coordinate is held at.
  Vector f = Vector::Ones(), bound = Vector::Zero();
  for (int i = 0; i < N; ++i) {
    if (newton[i] < lower[i]) {
      f[i] = 0.0;
      bound[i] = lower[i];
    } else if (newton[i] > upper[i]) {
      f[i] = 0.0;
      bound[i] = upper[i];
    }
  }
  Vector factored = Vector::Ones();
  for (int round = 1; round <= settings.active_set_rounds; ++round) {
    if (f != factored) {
      if (!factor_free<N>(H, f, out.factor)) return false;
      factored = f;
    }
    // The minimiser with the clamped coordinates held: H_ff x_f = -(g + H x_c)_f. The factor is the
    // identity on the clamped rows, where the right-hand side is zero.
    const Vector x_clamped = bound.cwiseProduct(Vector::Ones() - f);
    const Vector x = out.factor.solve(-(g + H * x_clamped).cwiseProduct(f)).cwiseProduct(f) + x_clamped;
    const Vector grad = g + H * x;
    bool changed = false;
    for (int i = 0; i < N; ++i) {
      if (f[i] == 1.0) {
        if (x[i] < lower[i] || x[i] > upper[i]) {  // leaves the box: clamp it where it left
          f[i] = 0.0;
          bound[i] = x[i] < lower[i] ? lower[i] : upper[i];
          changed = true;
        }
      } else if ((bound[i] == lower[i] && grad[i] < 0.0) || (bound[i] == upper[i] && grad[i] > 0.0)) {
        f[i] = 1.0;  // the gradient pulls it into the box: release it
        changed = true;
      }
    }
    if (changed) continue;
    out.iterations = round;
    out.status = BoxQpStatus::kConverged;
    // A clamped coordinate with a gradient of exactly zero counts as free, as in projected Newton.
    settle<N>(H, x, grad, lower, upper, factored, out);
    return true;
  }
  return false;
}

}  // namespace box_qp_detail

template <int N>
void solve_box_qp(const Eigen::Matrix<double, N, N>& H, const Eigen::Matrix<double, N, 1>& g,
                  const Eigen::Matrix<double, N, 1>& lower, const Eigen::Matrix<double, N, 1>& upper,
                  const Eigen::Matrix<double, N, 1>& x0, const BoxQpSettings& settings, BoxQpResult<N>& out) {
  using Vector = Eigen::Matrix<double, N, 1>;
  using box_qp_detail::factor_free;
  using box_qp_detail::free_mask;
  // Most nodes of a solve have the unconstrained minimiser -H^{-1} g inside the box: it is then the
  // box's minimiser too, found with one factorisation and no search (H positive definite).
  if (out.factor.factor(H)) {
    const Vector newton = -out.factor.solve(g);
    if ((newton.array() >= lower.array()).all() && (newton.array() <= upper.array()).all()) {
      out.x = newton;
      out.free = Vector::Ones();
      out.iterations = 1;
      out.status = BoxQpStatus::kConverged;
      return;
    }
    if (box_qp_detail::active_set<N>(H, g, lower, upper, newton, settings, out)) return;
  }
  const auto objective = [&](const Vector& v) { return v.dot(g) + 0.5 * v.dot(H * v); };
  Vector x = x0.cwiseMax(lower).cwiseMin(upper);
  double value = objective(x);
  double old_value = value;
  // The free set out.factor holds: none known, as the active set has spent the factor of all of H
  // (or H is not positive definite).
  Vector factored_free = Vector::Constant(-1.0);
  out.status = BoxQpStatus::kIterationLimit;
  out.iterations = 0;

  for (int iter = 0; iter < settings.max_iterations; ++iter) {
    if (iter > 0 && old_value - value < settings.min_relative_improvement * std::abs(old_value)) {
      out.status = BoxQpStatus::kConverged;
      break;
    }
    old_value = value;
    const Vector grad = g + H * x;
    const Vector f = free_mask<N>(x, grad, lower, upper);
    if (f.isZero(0.0)) {
      out.status = BoxQpStatus::kConverged;
      break;
    }
    if (f != factored_free) {
      if (!factor_free<N>(H, f, out.factor)) {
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
    const Vector x_clamped = x.cwiseProduct(Vector::Ones() - f);
    const Vector g_clamped = g + H * x_clamped;
    const Vector search = -out.factor.solve(g_clamped.cwiseProduct(f)) - x.cwiseProduct(f);
    const double sdotg = search.dot(grad);
    if (sdotg >= 0.0) {  // no descent left along the free dimensions: numerically at the optimum
      out.status = BoxQpStatus::kConverged;
      break;
    }
    double step = 1.0;
    Vector candidate = (x + step * search).cwiseMax(lower).cwiseMin(upper);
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

  box_qp_detail::settle<N>(H, x, g + H * x, lower, upper, factored_free, out);
}

}  // namespace bc
