#pragma once
// Control-limited iLQR over any problem (problem.hpp): a dynamics model with its state and control
// sizes fixed at compile time, and a cost made of terms (docs/method.md).
//
// Problem: from x(0) over N ticks, minimise J = sum_{t<N} l(t, x_t, u_t) + l_N(x_N) subject to
// x(t+1) = f(x(t), u(t)) and lower <= u(t) <= upper per axis.
//
// Solver: iLQR (Li and Todorov 2004) with the control limits inside the backward pass, as in
// control-limited DDP (Tassa, Mansard and Todorov, ICRA 2014): at each node the box-QP
//   min_du 0.5 du^T Quu du + Qu^T du   s.t.  lower - u <= du <= upper - u
// is solved exactly (box_qp.hpp: the Newton step, an active set method, projected Newton as the last
// resort) and the feedback gain acts on the free dimensions only
// (the clamped rows of K are zero), through the box-QP's L D L^T factor (ldlt.hpp).
// Levenberg-Marquardt regularisation Quu + mu I, raised when a backward pass or a line search fails
// and lowered after a success; a backtracking line search on alpha = 1, 1/2, 1/4, ... that accepts
// when actual / expected improvement exceeds c. Warm start
// from a given guess (e.g. the previous plan after shift_plan); multi-start from guesses the caller
// supplies, keeping the cheapest.
//
// All buffers are sized for max_horizon in the constructor: a solve allocates nothing.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "planning/control/box_qp.hpp"
#include "planning/control/problem.hpp"
// The paper's robot's fast path must be seen wherever its solver is instantiated.
#include "planning/control/double_integrator.hpp"
#include "planning/model/differential_arm.hpp"

namespace bc {

struct IlqrSettings {
  BoxQpSettings box_qp;               // the per-node box-QP
  int max_iterations = 50;            // outer iterations (backward pass + line search) per solve
  // s of wall clock per solve; 0 (the default) disables. For real-time use, a safety valve well
  // above a normal solve (e.g. 0.02): when it binds, the result depends on the machine's speed and
  // the same inputs no longer give the same bits, so it stays off unless asked for.
  double max_solve_time = 0.0;
  // Converged when the expected improvement of a full step is below abs + rel * |J|, or when a
  // full step (alpha = 1) improved J by less than rel * |J|. Cost units; with w_T = 100, 1e-6 is
  // the terminal cost of a 0.1 mm miss.
  double tolerance_abs = 1.0e-6;
  double tolerance_rel = 1.0e-4;
  int line_search_steps = 10;         // rollouts tried: alphas 1, 1/2, ..., 2^-(steps-1) when halving
  // After a rejected step, the next alpha from a parabola through J(0), the model's slope and the
  // rejected J (within [0.1, 0.5] of the last alpha) instead of alpha / 2: fewer rollouts to a short
  // step. The planners set it (GoalReacherSettings::default_ilqr_settings).
  bool line_search_interpolate = false;
  double line_search_accept = 1.0e-4; // c: accept when actual / expected improvement > c
  double mu_init = 0.0;               // initial regularisation (units of Quu); 0: plain Newton steps
  double mu_min = 1.0e-6;             // a raised mu starts here; a lowered one below it becomes 0
  double mu_max = 1.0e10;             // beyond this the solve is declared failed
  double mu_factor = 1.6;             // base of the geometric schedule (Tassa's delta_0)
  double mu_lower_above_alpha = 0.5;  // an accepted step at least this long lowers mu
  double mu_raise_below_alpha = 0.1;  // an accepted step at most this long raises mu
};

enum class IlqrStatus {
  kConverged,       // expected (undamped) or actual full-step improvement below the tolerances
  kIterationLimit,  // stopped at max_iterations; the plan is the best found (cost never increases)
  kTimeLimit,       // stopped at max_solve_time; the same
  kFailed,          // non-finite cost or regularisation beyond mu_max: keep the previous plan
};

const char* to_string(IlqrStatus status);

struct IlqrResult {
  IlqrStatus status = IlqrStatus::kConverged;
  bool converged = false;   // status == kConverged
  bool failed = false;      // status == kFailed: the caller should keep its previous plan
  int horizon = 0;          // N, ticks
  int iterations = 0;       // accepted steps
  int backward_passes = 0;  // including the failed ones and the final convergence check
  double initial_cost = 0.0;  // J of the initial guess (after clamping it to the limits)
  double cost = 0.0;          // J of the returned plan
  double expected_improvement = 0.0;  // of a full step from the returned plan, when last checked
  double regularization = 0.0;        // mu at the end
  double solve_time = 0.0;            // s, wall clock; solve_multistart: of all its solves
  int start_index = 0;      // solve_multistart: which guess won: 0 the given one, 1 + i candidate i
};

// How shift_plan fills the ticks past the end of the previous plan (receding horizons only; a
// shrinking horizon needs no fill).
enum class ShiftFill { kZero, kRepeatLast };

// The previous tick's plan for this tick: drops the first control (already applied) and returns
// `horizon` controls, padded per `fill` if the rest is shorter. Allocates nothing when
// controls.capacity() >= horizon.
template <class Control>
void shift_plan(std::vector<Control>& controls, int horizon, ShiftFill fill = ShiftFill::kZero) {
  if (!controls.empty()) controls.erase(controls.begin());
  const Control pad = (fill == ShiftFill::kRepeatLast && !controls.empty()) ? controls.back() : Control::Zero();
  controls.resize(static_cast<std::size_t>(std::max(horizon, 0)), pad);
}

template <class Dynamics>
class Ilqr {
 public:
  static constexpr int nx = Dynamics::kStates, nu = Dynamics::kControls;
  using State = typename Dynamics::State;
  using Control = typename Dynamics::Control;
  using StateMatrix = typename Dynamics::StateMatrix;
  using ControlMatrix = Eigen::Matrix<double, nu, nu>;
  using Gain = Eigen::Matrix<double, nu, nx>;

  // The problem is referenced, not copied: its cost's terms may change between solves (a new goal),
  // and it must outlive the solver. max_horizon: the longest horizon a solve may ask for, ticks; all
  // buffers are sized for it here.
  explicit Ilqr(const Problem<Dynamics>& problem, const IlqrSettings& settings = IlqrSettings{}, int max_horizon = 80);

  // Plans `horizon` ticks (1..max_horizon) from x0. initial_controls is the first guess: missing
  // ticks are zero, extra ones ignored, all clamped to the limits first.
  const IlqrResult& solve(const State& x0, int horizon, const std::vector<Control>& initial_controls);

  // As solve, but first also tries `candidates` further guesses, each solved for at most
  // candidate_iterations: guess(i, out) writes guess i (0..candidates-1) as `horizon` controls into
  // out (which has capacity for max_horizon). The cheapest of all is then solved to convergence.
  template <class Guess>
  const IlqrResult& solve_multistart(const State& x0, int horizon, const std::vector<Control>& initial_controls,
                                     int candidates, int candidate_iterations, Guess&& guess);

  const IlqrResult& result() const { return result_; }
  // The plan of the last solve: u(0..N-1), x(0..N).
  const std::vector<Control>& controls() const { return u_; }
  const std::vector<State>& states() const { return x_; }
  // The feedback law of the last backward pass: u = u(t) + k(t) + K(t) (x - x(t)). When the solve
  // stopped on its expected improvement that pass ran on the returned plan (k is then nearly
  // zero); otherwise on the plan before the last accepted step.
  const std::vector<Gain>& gains() const { return K_; }
  const std::vector<Control>& feedforward() const { return k_; }
  // J of the initial guess, then after each accepted step: non-increasing.
  const std::vector<double>& cost_history() const { return history_; }

  const Problem<Dynamics>& problem() const { return problem_; }
  const IlqrSettings& settings() const { return settings_; }
  // The cap on outer iterations of the next solves (IlqrSettings::max_iterations).
  void set_max_iterations(int max_iterations);
  int max_horizon() const { return max_horizon_; }

 private:
  const IlqrResult& solve_capped(const State& x0, int horizon, const std::vector<Control>& initial,
                                 int max_iterations);
  // The line search's acceptance test, negated, on a partial sum of the candidate's cost: true when
  // a step whose whole cost is at least J_partial is rejected (active: the cost's terms are all
  // nonnegative, so that the partial sum bounds the whole).
  struct StepTest {
    bool active;
    double J, expected, accept;
    bool operator()(double J_partial) const {
      const double ratio = expected > 0.0 ? (J - J_partial) / expected : (J_partial < J ? 1.0 : -1.0);
      return !(ratio > accept);
    }
  };
  double rollout(const State& x0);
  bool backward_pass(double mu, double& dV1, double& dV2);
  // The cost of the step alpha's rollout, or, once `rejects` rules it out, the partial sum so far.
  double forward_pass(const State& x0, double alpha, const StepTest& rejects);
  void resize_buffers(int n);

  const Problem<Dynamics>& problem_;
  IlqrSettings settings_;
  int max_horizon_;
  IlqrResult result_;
  // Nominal trajectory, candidate trajectory, the feedback law.
  std::vector<Control> u_, u_new_, k_;
  std::vector<State> x_, x_new_;
  std::vector<Gain> K_;
  std::vector<double> history_;
  // solve_multistart's scratch: the given guess, a candidate, the best controls so far.
  std::vector<Control> guess_, candidate_, best_u_;
  BoxQpResult<nu> qp_;
  Expansion<Dynamics> q_;
};

}  // namespace bc

#include "planning/control/ilqr_impl.hpp"

namespace bc {
// The shipped robots' solvers are compiled once, in ilqr.cpp.
extern template class Ilqr<HolonomicArm>;
extern template class Ilqr<DifferentialArm>;
}  // namespace bc
