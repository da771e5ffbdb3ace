#include "planning/control/ilqr.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bc {

const char* to_string(IlqrStatus status) {
  switch (status) {
    case IlqrStatus::kConverged: return "converged";
    case IlqrStatus::kIterationLimit: return "iteration limit";
    case IlqrStatus::kTimeLimit: return "time limit";
    case IlqrStatus::kFailed: return "failed";
  }
  return "unknown";
}

void shift_plan(std::vector<Vec4>& controls, int horizon, ShiftFill fill) {
  if (!controls.empty()) controls.erase(controls.begin());
  const Vec4 pad = (fill == ShiftFill::kRepeatLast && !controls.empty()) ? controls.back() : Vec4::Zero();
  controls.resize(static_cast<std::size_t>(std::max(horizon, 0)), pad);
}

namespace {

// Minimum-energy controls of the scalar double integrator v(t+1) = v + dt u, q(t+1) = q + dt v(t+1)
// from (q0, v0) over n ticks subject to up to three linear equalities, each q(k) = value or
// v(k) = value: u = C^T (C C^T)^{-1} (d - free response). Adds u(t) * dir to out[t], dir being the
// axis in command space (a joint, or a direction of the base).
struct Equality {
  int tick;       // k, 1..n
  bool velocity;  // v(k) instead of q(k)
  double value;
};

void add_min_energy(int n, double dt, double q0, double v0, const Equality* eq, int m, const Vec4& dir,
                    std::vector<Vec4>& out) {
  // Row i of C at tick t: q(k) depends on u(t), t < k, by dt^2 (k - t); v(k) by dt.
  const auto coeff = [&](const Equality& e, int t) {
    if (t >= e.tick) return 0.0;
    return e.velocity ? dt : dt * dt * static_cast<double>(e.tick - t);
  };
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  for (int i = 0; i < m; ++i) {
    const double k = static_cast<double>(eq[i].tick);
    d[i] = eq[i].value - (eq[i].velocity ? v0 : q0 + k * dt * v0);
    for (int j = 0; j < m; ++j) {
      double g = 0.0;
      for (int t = 0; t < n; ++t) g += coeff(eq[i], t) * coeff(eq[j], t);
      G(i, j) = g;
    }
  }
  // Unused rows get an identity so the solve stays 3x3; a tiny ridge covers the short horizons
  // where the equalities are dependent (n = 1: one control for a position and a velocity).
  for (int i = m; i < 3; ++i) G(i, i) = 1.0;
  G.diagonal().array() += 1.0e-12 * (1.0 + G.trace());
  const Eigen::Vector3d y = G.ldlt().solve(d);
  for (int t = 0; t < n; ++t) {
    double u = 0.0;
    for (int i = 0; i < m; ++i) u += coeff(eq[i], t) * y[i];
    out[static_cast<std::size_t>(t)] += u * dir;
  }
}

}  // namespace

void reach_guess(const RobotParams& robot, const Vec8& x0, const Vec2& goal, int horizon, double dt, double offset,
                 std::vector<Vec4>& out) {
  const int n = std::max(horizon, 0);
  out.resize(static_cast<std::size_t>(n));
  for (Vec4& u : out) u.setZero();
  if (n == 0) return;
  const Equality stop{n, true, 0.0};
  // Joints: to rest, each in its own axis.
  for (int j = 0; j < 2; ++j) {
    Vec4 dir = Vec4::Zero();
    dir[2 + j] = 1.0;
    add_min_energy(n, dt, 0.0, x0[rx::kDTheta1 + j], &stop, 1, dir, out);
  }
  // Where the joints come to rest, and hence where the base must go.
  Vec8 x = x0;
  for (int t = 0; t < n; ++t) x = robot_step(x, out[static_cast<std::size_t>(t)], dt);
  const Vec2 target = goal - (end_effector(robot, x) - x.head<2>());
  // Base: along the straight line to the target and sideways to it, two independent axes.
  const Vec2 along = target - x0.head<2>();
  const double length = along.norm();
  const Vec2 e_along = length > 1.0e-9 ? Vec2(along / length) : Vec2(1.0, 0.0);
  const Vec2 e_left(-e_along.y(), e_along.x());
  const Vec2 v0 = x0.segment<2>(rx::kBaseVx);
  Vec4 dir = Vec4::Zero();
  dir.head<2>() = e_along;
  const Equality to_target[2] = {{n, false, length}, stop};
  add_min_energy(n, dt, 0.0, v0.dot(e_along), to_target, 2, dir, out);
  dir.head<2>() = e_left;
  if (offset != 0.0 && n >= 4) {
    const Equality detour[3] = {{n / 2, false, offset}, {n, false, 0.0}, stop};
    add_min_energy(n, dt, 0.0, v0.dot(e_left), detour, 3, dir, out);
  } else {
    const Equality back[2] = {{n, false, 0.0}, stop};
    add_min_energy(n, dt, 0.0, v0.dot(e_left), back, 2, dir, out);
  }
  const Vec4 limit = robot_control_limit(robot);
  for (Vec4& u : out) u = u.cwiseMax(-limit).cwiseMin(limit);
}

IlqrSolver::IlqrSolver(const RobotParams& robot, const std::vector<Rect>& obstacles, const Vec2& world_size,
                       const IlqrSettings& settings, int max_horizon)
    : settings_(settings),
      cost_(robot, settings.cost, obstacles, world_size),
      max_horizon_(max_horizon),
      limit_(robot_control_limit(robot)) {
  if (max_horizon < 1) throw std::invalid_argument("IlqrSolver: max_horizon must be at least 1");
  const std::size_t n = static_cast<std::size_t>(max_horizon);
  for (auto* v : {&u_, &u_new_, &k_, &guess_, &candidate_, &best_u_}) v->reserve(n);
  x_.reserve(n + 1);
  x_new_.reserve(n + 1);
  K_.reserve(n);
  ee_.reserve(n);
  history_.reserve(static_cast<std::size_t>(std::max(settings.max_iterations, 0)) + 1);
  avoid_.reserve(n + 1);
}

void IlqrSolver::set_max_iterations(int max_iterations) {
  settings_.max_iterations = max_iterations;
  // Reserved once for the largest cap asked for: solves allocate nothing.
  history_.reserve(static_cast<std::size_t>(std::max(max_iterations, 0)) + 1);
}

void IlqrSolver::set_moving_obstacle(const std::vector<Vec2>& path, double margin, double weight,
                                     double arm_margin) {
  avoid_arm_margin_ = arm_margin;
  avoid_.assign(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(
                                                  std::min(path.size(), static_cast<std::size_t>(max_horizon_) + 1)));
  avoid_margin_ = margin;
  avoid_weight_ = weight;
}

double IlqrSolver::avoid_penalty(int t, const Vec8& x) const {
  if (static_cast<std::size_t>(t) >= avoid_.size()) return 0.0;
  const Vec2& c = avoid_[static_cast<std::size_t>(t)];
  double value = disc_penalty(x.head<2>(), c, avoid_margin_, avoid_weight_).value;
  if (avoid_arm_margin_ > 0.0) value += arm_disc_penalty(cost_.robot(), x, c, avoid_arm_margin_, avoid_weight_).value;
  return value;
}

void IlqrSolver::resize_buffers(int n) {
  const std::size_t s = static_cast<std::size_t>(n);
  u_new_.resize(s);
  k_.resize(s);
  K_.resize(s);
  ee_.resize(s);
  x_.resize(s + 1);
  x_new_.resize(s + 1);
}

double IlqrSolver::rollout(const Vec8& x0, const Vec2& goal) {
  const int n = static_cast<int>(u_.size());
  x_[0] = x0;
  double J = 0.0;
  for (int t = 0; t < n; ++t) {
    J += cost_.running(x_[t], u_[t]) + avoid_penalty(t, x_[t]);
    x_[t + 1] = robot_step(x_[t], u_[t], settings_.dt);
  }
  return J + cost_.terminal(x_[n], goal) + avoid_penalty(n, x_[n]);
}

double IlqrSolver::forward_pass(const Vec8& x0, const Vec2& goal, double alpha) {
  const int n = static_cast<int>(u_.size());
  x_new_[0] = x0;
  double J = 0.0;
  for (int t = 0; t < n; ++t) {
    const Vec8 dx = x_new_[t] - x_[t];
    // ubar + alpha k lies in the box (the box-QP's k does, and the box is convex); only the feedback
    // on the free dimensions can leave it, and the rollout projects that back (Tassa et al. 2014).
    // The plan's states are the rollout of these projected controls: nothing is clamped later.
    Vec4 u = u_[t] + alpha * k_[t] + K_[t] * dx;
    u = u.cwiseMax(-limit_).cwiseMin(limit_);
    u_new_[t] = u;
    J += cost_.running(x_new_[t], u) + avoid_penalty(t, x_new_[t]);
    x_new_[t + 1] = robot_step(x_new_[t], u, settings_.dt);
  }
  return J + cost_.terminal(x_new_[n], goal) + avoid_penalty(n, x_new_[n]);
}

bool IlqrSolver::backward_pass(const Vec2& goal, double mu, double& dV1, double& dV2) {
  const int n = static_cast<int>(u_.size());
  const double dt = settings_.dt, dt2 = dt * dt;
  const double two_lambda = 2.0 * cost_.settings().lambda_u;
  Vec8 Vx;
  Mat8 Vxx;
  cost_.terminal_derivatives(x_[n], goal, Vx, Vxx);
  const auto add_avoid = [&](int t, Vec8& gx, Mat8& hxx) {
    if (static_cast<std::size_t>(t) >= avoid_.size()) return;
    const Vec2& c = avoid_[static_cast<std::size_t>(t)];
    const BasePenalty a = disc_penalty(x_[t].head<2>(), c, avoid_margin_, avoid_weight_);
    gx.head<2>() += a.grad;
    hxx.topLeftCorner<2, 2>() += a.hess;
    if (avoid_arm_margin_ > 0.0) {
      const ArmPenalty arm = arm_disc_penalty(cost_.robot(), x_[t], c, avoid_arm_margin_, avoid_weight_);
      gx.head<4>() += arm.grad;
      hxx.topLeftCorner<4, 4>() += arm.hess;
    }
  };
  add_avoid(n, Vx, Vxx);
  dV1 = 0.0;
  dV2 = 0.0;
  Vec8 Qx;
  Mat8 Qxx;
  Mat48 Qux;
  for (int t = n - 1; t >= 0; --t) {
    const Vec4& u = u_[t];
    // A^T Vx = [v1; dt v1 + v2]; B^T Vx = dt (dt v1 + v2).
    const Vec4 w = dt * Vx.head<4>() + Vx.tail<4>();
    Qx.head<4>() = Vx.head<4>();
    Qx.tail<4>() = w;
    const Vec4 Qu = two_lambda * u + dt * w;
    // A^T V A = [P11, dt P11 + P12; dt P11 + P21, dt^2 P11 + dt (P12 + P21) + P22];
    // B^T V A = dt * (its bottom block row); B^T V B = dt^2 * (its bottom-right block).
    const auto P11 = Vxx.topLeftCorner<4, 4>();
    const auto P12 = Vxx.topRightCorner<4, 4>();
    const auto P21 = Vxx.bottomLeftCorner<4, 4>();
    const auto P22 = Vxx.bottomRightCorner<4, 4>();
    Qxx.topLeftCorner<4, 4>() = P11;
    Qxx.topRightCorner<4, 4>() = dt * P11 + P12;
    Qxx.bottomLeftCorner<4, 4>() = dt * P11 + P21;
    Qxx.bottomRightCorner<4, 4>() = dt2 * P11 + dt * (P12 + P21) + P22;
    Qux = dt * Qxx.bottomRows<4>();
    Mat4 Quu = dt2 * Qxx.bottomRightCorner<4, 4>();
    Quu.diagonal().array() += two_lambda;
    // The running state cost touches the base position only.
    const BasePenalty b = cost_.base_penalty_derivatives(x_[t].head<2>());
    Qx.head<2>() += b.grad;
    Qxx.topLeftCorner<2, 2>() += b.hess;
    add_avoid(t, Qx, Qxx);

    Mat4 H = Quu;
    H.diagonal().array() += mu;
    solve_box_qp(H, Qu, -limit_ - u, limit_ - u, k_[t], settings_.box_qp, qp_);
    if (!qp_.ok()) return false;
    const Vec4& k = qp_.x;
    // K = -H_ff^{-1} Qux on the free rows; the padded inverse has zero rows where clamped.
    Mat48& K = K_[t];
    K.noalias() = -qp_.free_inverse.lazyProduct(Qux);
    k_[t] = k;
    // Value update valid for any k, K (Tassa et al. 2012, eq. 11), with the unregularised Quu.
    // lazyProduct: at 8x4x8 Eigen would otherwise pick its blocked GEMM kernel.
    const Mat48 QuuK_Qux = Quu.lazyProduct(K) + Qux;
    Vx = Qx + K.transpose() * (Quu * k + Qu) + Qux.transpose() * k;
    Vxx = Qxx;
    Vxx.noalias() += K.transpose().lazyProduct(QuuK_Qux);
    Vxx.noalias() += Qux.transpose().lazyProduct(K);
    Vxx = 0.5 * (Vxx + Vxx.transpose()).eval();
    dV1 += k.dot(Qu);
    dV2 += 0.5 * k.dot(Quu * k);
  }
  return std::isfinite(dV1) && std::isfinite(dV2);
}

const IlqrResult& IlqrSolver::solve(const Vec8& x0, const Vec2& goal, int horizon,
                                    const std::vector<Vec4>& initial_controls) {
  return solve_capped(x0, goal, horizon, initial_controls, settings_.max_iterations);
}

const IlqrResult& IlqrSolver::solve_capped(const Vec8& x0, const Vec2& goal, int horizon,
                                           const std::vector<Vec4>& initial, int max_iterations) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  if (horizon < 1 || horizon > max_horizon_) {
    throw std::invalid_argument("IlqrSolver::solve: horizon " + std::to_string(horizon) + " outside 1.." +
                                std::to_string(max_horizon_));
  }
  // `initial` may be controls() itself: read its size before resizing, and copy index by index.
  const std::size_t given = std::min(initial.size(), static_cast<std::size_t>(horizon));
  const bool aliased = &initial == &u_;
  u_.resize(static_cast<std::size_t>(horizon));
  for (std::size_t t = 0; t < u_.size(); ++t) {
    const Vec4 u = t < given ? (aliased ? u_[t] : initial[t]) : Vec4::Zero();
    u_[t] = u.cwiseMax(-limit_).cwiseMin(limit_);
  }
  resize_buffers(horizon);
  for (Vec4& k : k_) k.setZero();
  for (Mat48& K : K_) K.setZero();

  IlqrResult& r = result_;
  r = IlqrResult{};
  r.horizon = horizon;
  history_.clear();
  double J = rollout(x0, goal);
  r.initial_cost = J;
  history_.push_back(J);
  const auto finish = [&](IlqrStatus status, double mu) -> const IlqrResult& {
    r.status = status;
    r.converged = status == IlqrStatus::kConverged;
    r.failed = status == IlqrStatus::kFailed;
    r.cost = J;
    r.regularization = mu;
    for (int t = 0; t < horizon; ++t) ee_[static_cast<std::size_t>(t)] = end_effector(cost_.robot(), x_[t + 1]);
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
  bool probed = false;  // an undamped convergence check since the last accepted step
  for (int iter = 0; iter < max_iterations; ++iter) {
    if (settings_.max_solve_time > 0.0 &&
        std::chrono::duration<double>(Clock::now() - start).count() > settings_.max_solve_time) {
      status = IlqrStatus::kTimeLimit;
      break;
    }
    double dV1 = 0.0, dV2 = 0.0;
    ++r.backward_passes;
    if (!backward_pass(goal, mu, dV1, dV2)) {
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
    for (int ls = 0; ls < settings_.line_search_steps; ++ls, alpha *= 0.5) {
      J_new = forward_pass(x0, goal, alpha);
      const double expected = -(alpha * dV1 + alpha * alpha * dV2);
      const double ratio = expected > 0.0 ? (J - J_new) / expected : (J_new < J ? 1.0 : -1.0);
      if (std::isfinite(J_new) && ratio > settings_.line_search_accept) {
        accepted = true;
        break;
      }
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

const IlqrResult& IlqrSolver::solve_multistart(const Vec8& x0, const Vec2& goal, int horizon,
                                               const std::vector<Vec4>& initial_controls,
                                               const MultiStartSettings& multistart) {
  const auto start = std::chrono::steady_clock::now();
  // The given guess may alias controls(), which every candidate solve overwrites: keep it aside.
  const std::size_t n = std::min(initial_controls.size(), static_cast<std::size_t>(std::max(horizon, 0)));
  guess_.assign(initial_controls.begin(), initial_controls.begin() + static_cast<std::ptrdiff_t>(n));
  const int cap = std::min(multistart.candidate_iterations, settings_.max_iterations);
  const int detours = std::clamp(multistart.detours, 0, 8);

  solve_capped(x0, goal, horizon, guess_, cap);
  bool have_best = !result_.failed;
  double best_cost = result_.cost;
  int best_index = 0;
  if (have_best) best_u_ = u_;
  const int first = multistart.straight ? 0 : 1;
  for (int i = first; i <= detours; ++i) {
    // i = 0: straight; then +d, -d, +2d, -2d, ...
    const double side = (i % 2 == 1) ? 1.0 : -1.0;
    const int multiple = (i + 1) / 2;  // 1, 1, 2, 2, ...
    const double offset = i == 0 ? 0.0 : side * multistart.detour_offset * static_cast<double>(multiple);
    reach_guess(cost_.robot(), x0, goal, horizon, settings_.dt, offset, candidate_);
    solve_capped(x0, goal, horizon, candidate_, cap);
    if (!result_.failed && (!have_best || result_.cost < best_cost)) {
      have_best = true;
      best_cost = result_.cost;
      best_index = 1 + i;
      best_u_ = u_;
    }
  }
  if (!have_best) return result_;  // every candidate failed; result_ says so
  solve_capped(x0, goal, horizon, best_u_, settings_.max_iterations);
  result_.start_index = best_index;
  result_.solve_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result_;
}

}  // namespace bc
