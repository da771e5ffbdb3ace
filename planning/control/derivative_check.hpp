#pragma once
// A finite-difference checker for a dynamics model and its cost terms (problem.hpp): run it on your
// own robot's model before you plan with it (docs/library.md). Central differences of step() against
// derivatives(), of each term's value against its gradient, and of its gradient against its Hessian.
// Terms with a Gauss-Newton Hessian differ from the finite-difference one by the dropped curvature
// (zero where the residual is zero): the Hessian errors are reported apart, and the Hessian's
// smallest eigenvalue with them, since the solver needs it positive semi-definite, not exact.
#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "planning/control/problem.hpp"

namespace bc {

// The largest absolute error of each derivative, relative to max(1, the largest entry of the
// analytic one).
struct DynamicsCheck {
  double A = 0.0;  // df/dx
  double B = 0.0;  // df/du
  bool ok(double tolerance = 1e-6) const { return A <= tolerance && B <= tolerance; }
};

struct CostTermCheck {
  double gradient_x = 0.0, gradient_u = 0.0;       // lx, lu against differences of the value
  double hessian_xx = 0.0, hessian_uu = 0.0, hessian_ux = 0.0;  // against differences of the gradient
  double min_eigenvalue = 0.0;  // of the analytic [lxx, lux^T; lux, luu] (or lxx without u)
  bool gradient_ok(double tolerance = 1e-6) const { return gradient_x <= tolerance && gradient_u <= tolerance; }
  bool hessian_ok(double tolerance = 1e-5) const {
    return hessian_xx <= tolerance && hessian_uu <= tolerance && hessian_ux <= tolerance;
  }
};

namespace derivative_check_detail {
template <class M>
double relative_error(const M& analytic, const M& numeric) {
  return (analytic - numeric).cwiseAbs().maxCoeff() / std::max(1.0, analytic.cwiseAbs().maxCoeff());
}
}  // namespace derivative_check_detail

// df/dx and df/du at (x, u) against central differences with step eps.
template <class Dynamics>
DynamicsCheck check_dynamics(const Dynamics& f, const typename Dynamics::State& x,
                             const typename Dynamics::Control& u, double eps = 1e-6) {
  using State = typename Dynamics::State;
  using Control = typename Dynamics::Control;
  typename Dynamics::StateMatrix A, An;
  typename Dynamics::ControlJacobian B, Bn;
  f.derivatives(x, u, A, B);
  for (int i = 0; i < Dynamics::kStates; ++i) {
    State xp = x, xm = x;
    xp[i] += eps;
    xm[i] -= eps;
    An.col(i) = (f.step(xp, u) - f.step(xm, u)) / (2.0 * eps);
  }
  for (int i = 0; i < Dynamics::kControls; ++i) {
    Control up = u, um = u;
    up[i] += eps;
    um[i] -= eps;
    Bn.col(i) = (f.step(x, up) - f.step(x, um)) / (2.0 * eps);
  }
  return {derivative_check_detail::relative_error(A, An), derivative_check_detail::relative_error(B, Bn)};
}

// One term at node t, state x and control u (null: a terminal or node term, which sees no control).
template <class Dynamics>
CostTermCheck check_cost_term(const CostTerm<Dynamics>& term, int t, const typename Dynamics::State& x,
                              const typename Dynamics::Control* u, double eps = 1e-6) {
  constexpr int nx = Dynamics::kStates, nu = Dynamics::kControls;
  using State = typename Dynamics::State;
  using Control = typename Dynamics::Control;
  using derivative_check_detail::relative_error;
  const auto derivatives = [&](const State& xs, const Control* us) {
    Expansion<Dynamics> q;
    q.set_zero();
    term.add_derivatives(t, xs, us, q);
    return q;
  };
  const Expansion<Dynamics> q = derivatives(x, u);
  Eigen::Matrix<double, nx, 1> gx;
  Eigen::Matrix<double, nx, nx> hxx;
  for (int i = 0; i < nx; ++i) {
    State xp = x, xm = x;
    xp[i] += eps;
    xm[i] -= eps;
    gx[i] = (term.value(t, xp, u) - term.value(t, xm, u)) / (2.0 * eps);
    hxx.col(i) = (derivatives(xp, u).Qx - derivatives(xm, u).Qx) / (2.0 * eps);
  }
  CostTermCheck c;
  c.gradient_x = relative_error(q.Qx, gx);
  c.hessian_xx = relative_error(q.Qxx, hxx);
  if (u) {
    Eigen::Matrix<double, nu, 1> gu;
    Eigen::Matrix<double, nu, nu> huu;
    Eigen::Matrix<double, nu, nx> hux;
    for (int i = 0; i < nu; ++i) {
      Control up = *u, um = *u;
      up[i] += eps;
      um[i] -= eps;
      gu[i] = (term.value(t, x, &up) - term.value(t, x, &um)) / (2.0 * eps);
      const Expansion<Dynamics> qp = derivatives(x, &up), qm = derivatives(x, &um);
      huu.col(i) = (qp.Qu - qm.Qu) / (2.0 * eps);
      hux.row(i) = ((qp.Qx - qm.Qx) / (2.0 * eps)).transpose();
    }
    c.gradient_u = relative_error(q.Qu, gu);
    c.hessian_uu = relative_error(q.Quu, huu);
    c.hessian_ux = relative_error(q.Qux, hux);
    Eigen::Matrix<double, nx + nu, nx + nu> H;
    H << q.Qxx, q.Qux.transpose(), q.Qux, q.Quu;
    c.min_eigenvalue = Eigen::SelfAdjointEigenSolver<decltype(H)>(0.5 * (H + H.transpose())).eigenvalues().minCoeff();
  } else {
    c.min_eigenvalue =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, nx, nx>>(0.5 * (q.Qxx + q.Qxx.transpose())).eigenvalues().minCoeff();
  }
  return c;
}

}  // namespace bc
