#pragma once
// The generic iLQR solver's implementation (ilqr.hpp). Included by ilqr.hpp; the shipped robots'
// instantiations are compiled once, in ilqr.cpp.
#include <algorithm>
#include <cmath>

#include "planning/control/ilqr.hpp"
#include "planning/model/force_inline.hpp"

namespace bc {

// The factor by which a rejected line-search step is shortened (IlqrSettings::line_search_interpolate).
// Halving walks down to a short step one rollout at a time. Interpolation jumps to the minimiser of
// the parabola through J(0), the model's slope dV1 at alpha = 0 and the rejected J(alpha) (Nocedal and
// Wright, section 3.5), kept within [0.1, 0.5] of alpha. J(alpha) may be a partial sum that already
// ruled the step out (forward_pass): a lower bound, which can only make the next step longer.
inline double line_search_factor(bool interpolate, double J0, double J_alpha, double alpha, double dV1) {
  if (!interpolate) return 0.5;
  if (!std::isfinite(J_alpha) || !(dV1 < 0.0)) return 0.1;
  const double curvature = (J_alpha - J0 - alpha * dV1) / (alpha * alpha);
  if (!(curvature > 0.0)) return 0.5;
  return std::clamp(-dV1 / (2.0 * curvature) / alpha, 0.1, 0.5);
}

template <class Dynamics>
Ilqr<Dynamics>::Ilqr(const Problem<Dynamics>& problem, const IlqrSettings& settings, int max_horizon)
    : problem_(problem), settings_(settings), max_horizon_(max_horizon) {
  if (max_horizon < 1) throw std::invalid_argument("Ilqr: max_horizon must be at least 1");
  const std::size_t n = static_cast<std::size_t>(max_horizon);
  for (auto* v : {&u_, &u_new_, &k_, &guess_, &candidate_, &best_u_}) v->reserve(n);
  x_.reserve(n + 1);
  x_new_.reserve(n + 1);
  K_.reserve(n);
  history_.reserve(static_cast<std::size_t>(std::max(settings.max_iterations, 0)) + 1);
}

template <class Dynamics>
void Ilqr<Dynamics>::set_max_iterations(int max_iterations) {
  settings_.max_iterations = max_iterations;
  // Reserved once for the largest cap asked for: solves allocate nothing.
  history_.reserve(static_cast<std::size_t>(std::max(max_iterations, 0)) + 1);
}

template <class Dynamics>
void Ilqr<Dynamics>::resize_buffers(int n) {
  const std::size_t s = static_cast<std::size_t>(n);
  u_new_.resize(s);
  k_.resize(s);
  K_.resize(s);
  x_.resize(s + 1);
  x_new_.resize(s + 1);
}

template <class Dynamics>
double Ilqr<Dynamics>::rollout(const State& x0) {
  const Cost<Dynamics>& cost = problem_.cost;
  const int n = static_cast<int>(u_.size());
  x_[0] = x0;
  double J = 0.0;
  for (int t = 0; t < n; ++t) {
    J += cost.running_value(t, x_[t], u_[t]);
    x_[t + 1] = problem_.dynamics.step(x_[t], u_[t]);
  }
  J += cost.terminal_value(n, x_[n]);
  return J + cost.node_value(n, x_[n]);
}

template <class Dynamics>
double Ilqr<Dynamics>::forward_pass(const State& x0, double alpha, const StepTest& rejects) {
  const Cost<Dynamics>& cost = problem_.cost;
  const int n = static_cast<int>(u_.size());
  x_new_[0] = x0;
  double J = 0.0;
  for (int t = 0; t < n; ++t) {
    // With nonnegative terms the sum so far bounds the whole from below, and the acceptance test is
    // monotone in it (rounding is monotone too): once it fails here it fails at the end, so the
    // rest of this rejected rollout is not needed. The same steps are accepted as with a full rollout.
    if (rejects.active && rejects(J)) return J;
    const State dx = x_new_[t] - x_[t];
    // ubar + alpha k lies in the box (the box-QP's k does, and the box is convex); only the feedback
    // on the free dimensions can leave it, and the rollout projects that back (Tassa et al. 2014).
    // The plan's states are the rollout of these projected controls: nothing is clamped later.
    Control u = u_[t] + alpha * k_[t] + K_[t] * dx;
    u = u.cwiseMax(problem_.lower).cwiseMin(problem_.upper);
    u_new_[t] = u;
    J += cost.running_value(t, x_new_[t], u);
    x_new_[t + 1] = problem_.dynamics.step(x_new_[t], u);
  }
  J += cost.terminal_value(n, x_new_[n]);
  return J + cost.node_value(n, x_new_[n]);
}

namespace ilqr_detail {

// One node's feedback gain and value update, from its Q expansion q, the box-QP's solution k, free
// set and factor (of H = Quu + mu I on the free dimensions), and the damping mu. Inlined into the
// backward pass: called as a function it cost 4 % of an evaluation's CPU time (Vx and Vxx then pass
// through memory, node after node).
//   K = -H_ff^{-1} Qux on the free rows, zero on the clamped ones: the factor's solve of Qux with its
//   clamped rows zeroed, keeping y = L^{-1} Qux,f for the value update.
//   Vx = Qx + K^T (Quu k + Qu) + Qux^T k, valid for any k, K (Tassa et al. 2012, eq. 11, with the
//   unregularised Quu).
//   Vxx = Qxx + K^T Quu K + K^T Qux + Qux^T K, which for this K is Qxx + Qux^T K - mu K^T K (on the
//   free rows H K = -Qux, so Quu K + Qux = -mu K; K is zero on the others), and
//   Qux^T K = -Qux,f^T H_ff^{-1} Qux,f = -y^T D^{-1} y: symmetric by construction, so its lower
//   triangle is kept and mirrored, and no product of K is formed unless mu > 0.
template <class Dynamics>
BC_FORCE_INLINE void gain_and_value(const Expansion<Dynamics>& q, const typename Dynamics::Control& k,
                                    const BoxQpResult<Dynamics::kControls>& qp, double mu,
                                    Eigen::Matrix<double, Dynamics::kControls, Dynamics::kStates>& K,
                                    typename Dynamics::State& Vx, typename Dynamics::StateMatrix& Vxx) {
  using State = typename Dynamics::State;
  constexpr int nx = Dynamics::kStates, nu = Dynamics::kControls;
  const Ldlt<nu>& F = qp.factor;
  // In the solves' transposed layout (ldlt.hpp): y = L^{-1} Qux,f, then kt = -K^T.
  Eigen::Matrix<double, nx, nu> y = q.Qux.transpose();
  for (int i = 0; i < nu; ++i) {
    if (qp.free[i] == 0.0) y.col(i).setZero();
  }
  F.forward(y);
  Eigen::Matrix<double, nx, nu> kt = y;
  F.scale(kt);
  F.backward(kt);  // kt = (H_ff^{-1} Qux,f)^T = -K^T
  K = -kt.transpose();
  Vx = q.Qx + K.transpose() * (q.Quu * k + q.Qu) + q.Qux.transpose() * k;
  Vxx = q.Qxx;
  for (int i = 0; i < nu; ++i) {
    if (qp.free[i] == 0.0) continue;  // y's column is zero there
    const State yi = y.col(i);
    Vxx.noalias() -= (yi * F.inv_d[i]) * yi.transpose();
  }
  if (mu > 0.0) {
    for (int i = 0; i < nu; ++i) {
      const State ki = kt.col(i);  // minus row i of K
      Vxx.noalias() -= (mu * ki) * ki.transpose();
    }
  }
  Vxx.template triangularView<Eigen::StrictlyUpper>() = Vxx.transpose();
}

}  // namespace ilqr_detail

template <class Dynamics>
bool Ilqr<Dynamics>::backward_pass(double mu, double& dV1, double& dV2) {
  const Cost<Dynamics>& cost = problem_.cost;
  const int n = static_cast<int>(u_.size());
  q_.set_zero();
  cost.add_terminal_derivatives(n, x_[n], q_);
  State Vx = q_.Qx;
  StateMatrix Vxx = q_.Qxx;
  dV1 = 0.0;
  dV2 = 0.0;
  for (int t = n - 1; t >= 0; --t) {
    const Control& u = u_[t];
    DynamicsExpansion<Dynamics>::apply(problem_.dynamics, x_[t], u, Vx, Vxx, q_);
    cost.add_running_derivatives(t, x_[t], u, q_);
    const ControlMatrix& Quu = q_.Quu;
    const Control& Qu = q_.Qu;

    ControlMatrix H = Quu;
    H.diagonal().array() += mu;
    solve_box_qp<nu>(H, Qu, problem_.lower - u, problem_.upper - u, k_[t], settings_.box_qp, qp_);
    if (!qp_.ok()) return false;
    const Control& k = qp_.x;
    k_[t] = k;
    ilqr_detail::gain_and_value(q_, k, qp_, mu, K_[t], Vx, Vxx);
    dV1 += k.dot(Qu);
    dV2 += 0.5 * k.dot(Quu * k);
  }
  return std::isfinite(dV1) && std::isfinite(dV2);
}

template <class Dynamics>
const IlqrResult& Ilqr<Dynamics>::solve(const State& x0, int horizon, const std::vector<Control>& initial_controls) {
  return solve_capped(x0, horizon, initial_controls, settings_.max_iterations);
}

template <class Dynamics>
const IlqrResult& Ilqr<Dynamics>::solve_capped(const State& x0, int horizon, const std::vector<Control>& initial,
                                               int max_iterations) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  if (horizon < 1 || horizon > max_horizon_) {
    throw std::invalid_argument("Ilqr::solve: horizon " + std::to_string(horizon) + " outside 1.." +
                                std::to_string(max_horizon_));
  }
  // `initial` may be controls() itself: read its size before resizing, and copy index by index.
  const std::size_t given = std::min(initial.size(), static_cast<std::size_t>(horizon));
  const bool aliased = &initial == &u_;
  u_.resize(static_cast<std::size_t>(horizon));
  for (std::size_t t = 0; t < u_.size(); ++t) {
    const Control u = t < given ? (aliased ? u_[t] : initial[t]) : Control::Zero();
    u_[t] = u.cwiseMax(problem_.lower).cwiseMin(problem_.upper);
  }
  resize_buffers(horizon);
  for (Control& k : k_) k.setZero();
  for (Gain& K : K_) K.setZero();

  IlqrResult& r = result_;
  r = IlqrResult{};
  r.horizon = horizon;
  history_.clear();
  double J = rollout(x0);
  r.initial_cost = J;
  history_.push_back(J);
  const auto finish = [&](IlqrStatus status, double mu) -> const IlqrResult& {
    r.status = status;
    r.converged = status == IlqrStatus::kConverged;
    r.failed = status == IlqrStatus::kFailed;
    r.cost = J;
    r.regularization = mu;
    r.solve_time = std::chrono::duration<double>(Clock::now() - start).count();
    return r;
  };
  if (!std::isfinite(J)) return finish(IlqrStatus::kFailed, 0.0);

  double mu = settings_.mu_init, dmu = 1.0;
  const double f = settings_.mu_factor;
  // Tassa's schedule: the factor itself grows while failures repeat, so mu escapes quickly.
  const auto raise = [&]() {
    dmu = std::max(dmu * f, f);
    mu = std::max(mu * dmu, settings_.mu_min);
  };
  const auto lower = [&]() {
    dmu = std::min(dmu / f, 1.0 / f);
    mu = mu * dmu;
    if (mu < settings_.mu_min) mu = 0.0;
  };

  IlqrStatus status = IlqrStatus::kIterationLimit;
  const bool early_exit = problem_.cost.nonnegative();
  bool probed = false;  // an undamped convergence check since the last accepted step
  for (int iter = 0; iter < max_iterations; ++iter) {
    if (settings_.max_solve_time > 0.0 &&
        std::chrono::duration<double>(Clock::now() - start).count() > settings_.max_solve_time) {
      status = IlqrStatus::kTimeLimit;
      break;
    }
    double dV1 = 0.0, dV2 = 0.0;
    ++r.backward_passes;
    if (!backward_pass(mu, dV1, dV2)) {
      raise();
      if (mu > settings_.mu_max) {
        status = IlqrStatus::kFailed;
        break;
      }
      continue;
    }
    const double expected_full = -(dV1 + dV2);
    r.expected_improvement = expected_full;
    if (expected_full < settings_.tolerance_abs + settings_.tolerance_rel * std::abs(J)) {
      // A damped step is short because of the damping: before stopping, ask the undamped model
      // once (since the last accepted step) whether it too expects nothing.
      if (mu == 0.0 || probed) {
        status = IlqrStatus::kConverged;
        break;
      }
      probed = true;
      mu = 0.0;
      dmu = 1.0;
      continue;
    }
    bool accepted = false;
    double alpha = 1.0, J_new = J;
    for (int ls = 0; ls < settings_.line_search_steps; ++ls) {
      const double expected = -(alpha * dV1 + alpha * alpha * dV2);
      const StepTest rejects{early_exit, J, expected, settings_.line_search_accept};
      J_new = forward_pass(x0, alpha, rejects);
      const double ratio = expected > 0.0 ? (J - J_new) / expected : (J_new < J ? 1.0 : -1.0);
      if (std::isfinite(J_new) && ratio > settings_.line_search_accept) {
        accepted = true;
        break;
      }
      alpha *= line_search_factor(settings_.line_search_interpolate, J, J_new, alpha, dV1);
    }
    if (!accepted) {
      raise();
      if (mu > settings_.mu_max) {
        status = IlqrStatus::kFailed;
        break;
      }
      continue;
    }
    std::swap(u_, u_new_);
    std::swap(x_, x_new_);
    const double J_old = J;
    J = J_new;
    history_.push_back(J);
    ++r.iterations;
    probed = false;
    // A step that needed a short alpha says the quadratic model is poor this far out: damp the next
    // one (Crocoddyl does the same); a long step earns less damping.
    if (alpha >= settings_.mu_lower_above_alpha) {
      lower();
    } else if (alpha <= settings_.mu_raise_below_alpha) {
      raise();
    }
    // Only a full step may stop on a small actual change: a short one is small because alpha was.
    if (alpha == 1.0 && J_old - J < settings_.tolerance_rel * std::abs(J_old)) {
      status = IlqrStatus::kConverged;
      break;
    }
  }
  return finish(status, mu);
}

template <class Dynamics>
template <class Guess>
const IlqrResult& Ilqr<Dynamics>::solve_multistart(const State& x0, int horizon,
                                                   const std::vector<Control>& initial_controls, int candidates,
                                                   int candidate_iterations, Guess&& guess) {
  const auto start = std::chrono::steady_clock::now();
  // The given guess may alias controls(), which every candidate solve overwrites: keep it aside.
  const std::size_t n = std::min(initial_controls.size(), static_cast<std::size_t>(std::max(horizon, 0)));
  guess_.assign(initial_controls.begin(), initial_controls.begin() + static_cast<std::ptrdiff_t>(n));
  const int cap = std::min(candidate_iterations, settings_.max_iterations);

  solve_capped(x0, horizon, guess_, cap);
  bool have_best = !result_.failed;
  double best_cost = result_.cost;
  int best_index = 0;
  if (have_best) best_u_ = u_;
  for (int i = 0; i < candidates; ++i) {
    guess(i, candidate_);
    solve_capped(x0, horizon, candidate_, cap);
    if (!result_.failed && (!have_best || result_.cost < best_cost)) {
      have_best = true;
      best_cost = result_.cost;
      best_index = 1 + i;
      best_u_ = u_;
    }
  }
  if (!have_best) return result_;  // every candidate failed; result_ says so
  solve_capped(x0, horizon, best_u_, settings_.max_iterations);
  result_.start_index = best_index;
  result_.solve_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result_;
}

}  // namespace bc
