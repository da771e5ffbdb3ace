#pragma once
// Control-limited iLQR for the robot (docs/method.md).
//
// Problem: from x(0) over N ticks (shrinking horizon: N = T - t), minimise the RobotCost
// (planning/control/robot_cost.hpp) subject to x(t+1) = A x(t) + B u(t), A = [I, dt I; 0, I],
// B = [dt^2 I; dt I], and -u_max <= u(t) <= u_max per axis (robot_control_limit()).
//
// Solver: iLQR (Li and Todorov 2004) with the control limits inside the backward pass, as in
// control-limited DDP (Tassa, Mansard and Todorov, ICRA 2014): at each node the box-QP
//   min_du 0.5 du^T Quu du + Qu^T du   s.t.  -u_max - u <= du <= u_max - u
// is solved by projected Newton (box_qp.hpp) and the feedback gain acts on the free dimensions only
// (the clamped rows of K are zero). Levenberg-Marquardt regularisation Quu + mu I, raised when a
// backward pass or a line search fails and lowered after a success; a backtracking line search on
// alpha = 1, 1/2, 1/4, ... that accepts when actual / expected improvement exceeds c.
// The structure of A and B is used throughout: B = A [0; dt I], so B^T V B, B^T V A and A^T V A are
// sums of scaled 4x4 blocks of V, with no 8x8 products.
//
// All buffers are sized for max_horizon in the constructor: a solve allocates nothing.
#include <vector>

#include "planning/control/box_qp.hpp"
#include "planning/control/robot_cost.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/model/types.hpp"

namespace bc {

using Mat48 = Eigen::Matrix<double, 4, 8>;

struct IlqrSettings {
  double dt = 0.1;                    // s per tick (the model's A and B)
  RobotCostSettings cost;             // weights and margins of the cost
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
  int line_search_steps = 10;         // alphas 1, 1/2, ..., 2^-(steps-1)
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
  int start_index = 0;      // solve_multistart: which guess won: 0 the given one, 1 the straight
                            // reach guess, 1 + i detour i = 1, 2, ... (offsets +d, -d, +2d, ...)
};

// How shift_plan fills the ticks past the end of the previous plan (receding horizons only; a
// shrinking horizon needs no fill).
enum class ShiftFill { kZero, kRepeatLast };

// The previous tick's plan for this tick: drops the first control (already applied) and returns
// `horizon` controls, padded per `fill` if the rest is shorter. Allocates nothing when
// controls.capacity() >= horizon.
void shift_plan(std::vector<Vec4>& controls, int horizon, ShiftFill fill = ShiftFill::kZero);

// Settings of solve_multistart: besides the given guess, a straight reach guess and `detours`
// sideways-detour reach guesses (reach_guess), each solved for at most candidate_iterations; the
// cheapest is then solved to convergence.
struct MultiStartSettings {
  int candidate_iterations = 10;  // iteration cap of each candidate's short solve
  bool straight = true;           // also try reach_guess with no detour
  int detours = 2;                // 0..8: reach guesses with offsets +d, -d, +2d, -2d, ...
  double detour_offset = 0.8;     // d, m: sideways distance of a detour at mid-horizon
};

// A cold-start guess that needs no solve: the minimum-energy controls (per axis, in closed form)
// that bring the joints to rest and move the base, to rest, to where the end effector meets the
// goal with the arm as it will then be, p_R = goal - (FK_E - p_R); with offset != 0 the base also
// passes `offset` m to the left of the straight line (negative: right) at mid-horizon, a detour
// around whatever stands on that line. Clamped to the robot's limits, so a short horizon may fall
// short. Writes `horizon` controls into out (no allocation if its capacity suffices).
void reach_guess(const RobotParams& robot, const Vec8& x0, const Vec2& goal, int horizon, double dt, double offset,
                 std::vector<Vec4>& out);

class IlqrSolver {
 public:
  // world_size: the world rectangle [0, w] x [0, h], m. max_horizon: the longest horizon a solve
  // may ask for, ticks; all buffers are sized for it here.
  IlqrSolver(const RobotParams& robot, const std::vector<Rect>& obstacles, const Vec2& world_size,
             const IlqrSettings& settings = IlqrSettings{}, int max_horizon = 80);

  // Plans `horizon` ticks (1..max_horizon) from x0 towards `goal` for the end effector at the last
  // tick. initial_controls is the first guess (e.g. the previous plan after shift_plan): missing
  // ticks are zero, extra ones ignored, all clamped to the limits first.
  const IlqrResult& solve(const Vec8& x0, const Vec2& goal, int horizon, const std::vector<Vec4>& initial_controls);

  // As solve, but also tries reach and detour guesses (MultiStartSettings) and keeps the cheapest:
  // the escape from the local minimum of the obstacle hinge where the base waits behind an obstacle
  // that stands on the straight line to its goal. Up to 2 + detours short solves plus a final one.
  const IlqrResult& solve_multistart(const Vec8& x0, const Vec2& goal, int horizon,
                                     const std::vector<Vec4>& initial_controls,
                                     const MultiStartSettings& multistart = MultiStartSettings{});

  // A moving disc the base keeps clear of, such as the balloon on its predicted path: path[t] is its
  // centre at tick t of the next solves (t = 0 is x0's tick; ticks past the path's end are free),
  // penalised by disc_penalty(p_R(t), path[t], margin, weight) in the running and terminal costs.
  // The base running into the balloon knocks it off the path the goal was predicted on.
  // `arm_margin` > 0 keeps the colliding links that far from it too (arm_disc_penalty, same weight).
  void set_moving_obstacle(const std::vector<Vec2>& path, double margin, double weight, double arm_margin = 0.0);
  void clear_moving_obstacle() { avoid_.clear(); }

  const IlqrResult& result() const { return result_; }
  // The plan of the last solve: u(0..N-1), x(0..N), FK_E(x(1..N)).
  const std::vector<Vec4>& controls() const { return u_; }
  const std::vector<Vec8>& states() const { return x_; }
  const std::vector<Vec2>& end_effector_path() const { return ee_; }
  // The feedback law of the last backward pass: u = u(t) + k(t) + K(t) (x - x(t)). When the solve
  // stopped on its expected improvement that pass ran on the returned plan (k is then nearly
  // zero); otherwise on the plan before the last accepted step.
  const std::vector<Mat48>& gains() const { return K_; }
  const std::vector<Vec4>& feedforward() const { return k_; }
  // J of the initial guess, then after each accepted step: non-increasing.
  const std::vector<double>& cost_history() const { return history_; }

  const RobotCost& cost() const { return cost_; }
  const IlqrSettings& settings() const { return settings_; }
  // The cap on outer iterations of the next solves (IlqrSettings::max_iterations): a planner may
  // allow more on its short final plans, whose iterations are cheap.
  void set_max_iterations(int max_iterations);
  int max_horizon() const { return max_horizon_; }
  const Vec4& control_limit() const { return limit_; }

 private:
  const IlqrResult& solve_capped(const Vec8& x0, const Vec2& goal, int horizon, const std::vector<Vec4>& initial,
                                 int max_iterations);
  double rollout(const Vec8& x0, const Vec2& goal);
  bool backward_pass(const Vec2& goal, double mu, double& dV1, double& dV2);
  double forward_pass(const Vec8& x0, const Vec2& goal, double alpha);
  void resize_buffers(int n);

  IlqrSettings settings_;
  RobotCost cost_;
  int max_horizon_;
  Vec4 limit_;
  IlqrResult result_;
  // Nominal trajectory, candidate trajectory, the feedback law.
  std::vector<Vec4> u_, u_new_, k_;
  std::vector<Vec8> x_, x_new_;
  std::vector<Mat48> K_;
  std::vector<Vec2> ee_;
  std::vector<double> history_;
  // solve_multistart's scratch: the given guess, a detour guess, the best controls so far.
  std::vector<Vec4> guess_, candidate_, best_u_;
  BoxQpResult qp_;
  // The moving obstacle (set_moving_obstacle).
  double avoid_penalty(int t, const Vec8& x) const;
  std::vector<Vec2> avoid_;
  double avoid_margin_ = 0.0;
  double avoid_weight_ = 0.0;
  double avoid_arm_margin_ = 0.0;
};

}  // namespace bc
