// Control-limited iLQR: against a finite-horizon Riccati solve on a linear-quadratic problem, and on
// the robot's nonlinear problem (monotone cost, limits, detours, the paper's scene).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "control/arm_solver.hpp"
#include "planning/control/arm_cost.hpp"
#include "planning/control/ilqr.hpp"
#include "planning/control/reach_guess.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

using test::ArmSolver;

std::vector<Rect> paper_obstacles() {
  std::vector<Rect> obs;
  for (const Vec2& c : {Vec2(2.0, 2.0), Vec2(4.0, 2.0), Vec2(2.0, 4.0), Vec2(4.0, 4.0)}) obs.push_back(Rect{c, Vec2(0.4, 0.4)});
  return obs;
}

const Vec2 kWorld(6.0, 6.0);

IlqrSettings deterministic_settings() {
  IlqrSettings s;
  s.max_solve_time = 0.0;  // no wall-clock cap: results must not depend on the machine's load
  return s;
}

// The smallest distance from the base to any obstacle rectangle along the plan, minus the
// hinge's margin (negative: inside a margin), and the smallest distance to a rectangle.
struct Clearance {
  double to_margin = std::numeric_limits<double>::infinity();
  double to_rect = std::numeric_limits<double>::infinity();
};
Clearance clearance(const ArmSolver& s) {
  Clearance c;
  for (const Vec8& x : s.states()) {
    for (int i = 0; i < static_cast<int>(s.cost().hinges().obstacles().size()); ++i) {
      const Rect& r = s.cost().hinges().obstacles()[static_cast<std::size_t>(i)];
      const Vec2 q = (x.head<2>() - r.center).cwiseAbs() - 0.5 * r.size;
      const double d = q.maxCoeff() > 0.0 ? q.cwiseMax(0.0).norm() : q.maxCoeff();
      c.to_rect = std::min(c.to_rect, d);
      c.to_margin = std::min(c.to_margin, d - s.cost().hinges().obstacle_margin(i));
    }
  }
  return c;
}

double ee_error(const ArmSolver& s, const Vec2& goal) { return (s.end_effector_path().back() - goal).norm(); }

TEST(Ilqr, LinearQuadraticConvergesInOneIterationToRiccati) {
  // Same A, B; cost lambda ||u||^2 + (x_N - x*)^T W (x_N - x*) and nothing else (a problem of its
  // own: the control effort and a terminal StateQuadratic), limits far away.
  RobotParams params;
  params.max_base_accel = 1e6;
  params.max_joint_accel = 1e6;
  const HolonomicArm robot(params, 0.1);
  Rng rng(42);
  Mat8 M;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) M(i, j) = rng.uniform(-1.0, 1.0);
  const Mat8 W = M * M.transpose() + 0.5 * Mat8::Identity();
  Vec8 target, x0;
  for (int i = 0; i < 8; ++i) {
    target[i] = rng.uniform(-1.0, 1.0);
    x0[i] = rng.uniform(-1.0, 1.0);
  }
  const int N = 40;
  const double dt = robot.dt(), lambda = 1e-2;

  // Riccati on V_t(x) = x^T S x + 2 s^T x + c with the dense matrices.
  const Mat8 A = robot_A(dt);
  const Mat84 B = robot_B(dt);
  std::vector<Eigen::Matrix<double, 4, 8>> K(N);
  std::vector<Vec4> k(N);
  Mat8 S = W;
  Vec8 sv = -W * target;
  for (int t = N - 1; t >= 0; --t) {
    const Mat4 G = lambda * Mat4::Identity() + B.transpose() * S * B;
    const Eigen::LDLT<Mat4> ldlt(G);
    K[t] = -ldlt.solve(B.transpose() * S * A);
    k[t] = -ldlt.solve(B.transpose() * sv);
    const Mat8 S_next = A.transpose() * S * A + A.transpose() * S * B * K[t];
    sv = A.transpose() * sv + A.transpose() * S * B * k[t];
    S = 0.5 * (S_next + S_next.transpose());
  }
  std::vector<Vec4> u_opt(N);
  Vec8 x = x0;
  double J_opt = 0.0;
  for (int t = 0; t < N; ++t) {
    u_opt[t] = K[t] * x + k[t];
    J_opt += lambda * u_opt[t].squaredNorm();
    x = A * x + B * u_opt[t];
  }
  J_opt += (x - target).dot(W * (x - target));

  const ControlEffort<HolonomicArm> effort(lambda);
  const StateQuadratic<HolonomicArm> terminal(W, target);
  Problem<HolonomicArm> problem{robot, {}, -robot.control_limit(), robot.control_limit()};
  problem.cost.running = {&effort};
  problem.cost.terminal = {&terminal};
  Ilqr<HolonomicArm> solver(problem, deterministic_settings(), N);
  std::vector<Vec4> guess(N);
  for (Vec4& u : guess) u = Vec4(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  const IlqrResult& r = solver.solve(x0, N, guess);
  EXPECT_TRUE(r.converged) << to_string(r.status);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_NEAR(r.cost, J_opt, 1e-8 * std::max(1.0, J_opt));
  double gain_error = 0.0, gain_scale = 0.0, control_error = 0.0;
  for (int t = 0; t < N; ++t) {
    gain_error = std::max(gain_error, (solver.gains()[t] - K[t]).cwiseAbs().maxCoeff());
    gain_scale = std::max(gain_scale, K[t].cwiseAbs().maxCoeff());
    control_error = std::max(control_error, (solver.controls()[t] - u_opt[t]).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(gain_scale, 1.0);  // nontrivial gains
  EXPECT_LT(gain_error, 1e-8 * gain_scale);
  EXPECT_LT(control_error, 1e-8);
}

TEST(Ilqr, CostNeverIncreasesBetweenAcceptedIterations) {
  // Nonlinear FK, obstacles on the way (the straight line to (3, 3) passes the (2, 2) obstacle),
  // walls, from rest with a zero guess.
  ArmSolver solver(RobotParams{}, paper_obstacles(), kWorld, deterministic_settings(), 80);
  const Vec2 goal(3.0, 3.0);
  const IlqrResult& r = solver.solve(robot_start_state(RobotParams{}), goal, 80, {});
  ASSERT_FALSE(r.failed);
  const std::vector<double>& h = solver.cost_history();
  ASSERT_EQ(static_cast<int>(h.size()), r.iterations + 1);
  EXPECT_GE(h.size(), 10u);
  for (std::size_t i = 1; i < h.size(); ++i) EXPECT_LT(h[i], h[i - 1]) << "iteration " << i;
  EXPECT_DOUBLE_EQ(h.front(), r.initial_cost);
  EXPECT_DOUBLE_EQ(h.back(), r.cost);
  EXPECT_LT(r.cost, 1e-3 * r.initial_cost);
}

TEST(Ilqr, SetMaxIterationsCapsTheNextSolves) {
  // The problem of CostNeverIncreasesBetweenAcceptedIterations takes 10 or more iterations.
  ArmSolver solver(RobotParams{}, paper_obstacles(), kWorld, deterministic_settings(), 80);
  const Vec2 goal(3.0, 3.0);
  const Vec8 x0 = robot_start_state(RobotParams{});
  solver.set_max_iterations(3);
  const IlqrResult& capped = solver.solve(x0, goal, 80, {});
  EXPECT_EQ(capped.status, IlqrStatus::kIterationLimit);
  EXPECT_EQ(capped.iterations, 3);
  EXPECT_EQ(solver.settings().max_iterations, 3);
  const double capped_cost = capped.cost;
  solver.set_max_iterations(50);
  const IlqrResult& more = solver.solve(x0, goal, 80, {});
  EXPECT_GT(more.iterations, 3);
  EXPECT_LT(more.cost, capped_cost);
}

TEST(Ilqr, ControlsStayWithinLimitsWhereTheUnconstrainedOptimumWouldNot) {
  // A far goal with a short horizon: 1 s to bring the end effector from near (0.4, 0.6) to (3, 2).
  const RobotParams robot;
  const Vec8 x0 = robot_start_state(robot);
  const Vec2 goal(3.0, 2.0);
  const int N = 10;
  const IlqrSettings s = deterministic_settings();
  ArmCostSettings cost;
  cost.w_wall = 0.0;  // keep the problem about the limits
  const double dt = 0.1;

  RobotParams unlimited = robot;
  unlimited.max_base_accel = 1e6;
  unlimited.max_joint_accel = 1e6;
  ArmSolver free_solver(unlimited, {}, kWorld, s, N, cost, dt);
  free_solver.solve(x0, goal, N, {});
  ASSERT_FALSE(free_solver.result().failed);
  const Vec4 limit = robot_control_limit(robot);
  double worst = 0.0;
  for (const Vec4& u : free_solver.controls()) worst = std::max(worst, u.cwiseAbs().cwiseQuotient(limit).maxCoeff());
  EXPECT_GT(worst, 1.5);  // the unconstrained optimum breaks the limits

  ArmSolver solver(robot, {}, kWorld, s, N, cost, dt);
  const IlqrResult& r = solver.solve(x0, goal, N, {});
  ASSERT_FALSE(r.failed);
  int saturated = 0, zero_rows = 0;
  for (int t = 0; t < N; ++t) {
    const Vec4& u = solver.controls()[t];
    for (int i = 0; i < 4; ++i) {
      EXPECT_LE(std::abs(u[i]), limit[i]) << "t " << t << " axis " << i;
      const bool at_limit = std::abs(u[i]) == limit[i];
      saturated += at_limit;
      // The feedback acts on the free dimensions only: a zero row of K is a clamped control.
      if (solver.gains()[t].row(i).isZero(0.0)) {
        ++zero_rows;
        EXPECT_TRUE(at_limit) << "t " << t << " axis " << i;
      }
    }
    // The plan is the rollout of its own controls: nothing was clamped after the solve.
    EXPECT_EQ(solver.states()[t + 1], robot_step(solver.states()[t], u, dt));
  }
  EXPECT_GT(saturated, 10);
  EXPECT_GT(zero_rows, 0);

  // Clamping the unconstrained optimum after the fact is feasible but worse.
  Vec8 x = x0;
  double clamped_cost = 0.0;
  // The solver's own cost of that plan (its goal is still `goal`): running terms per tick, terminal at N.
  const Cost<HolonomicArm>& J = solver.cost().cost();
  int t = 0;
  for (const Vec4& u_free : free_solver.controls()) {
    const Vec4 u = u_free.cwiseMax(-limit).cwiseMin(limit);
    clamped_cost += J.running_value(t++, x, u);
    x = robot_step(x, u, dt);
  }
  clamped_cost += J.terminal_value(N, x);
  EXPECT_LT(r.cost, 0.9 * clamped_cost);
}

TEST(Ilqr, PaperSceneFullHorizonReachesTheGoalClearOfObstacles) {
  const RobotParams robot;
  ArmSolver solver(robot, paper_obstacles(), kWorld, deterministic_settings(), 80);
  const Vec2 goal(3.0, 1.2);
  const IlqrResult& r = solver.solve(robot_start_state(robot), goal, 80, {});
  ASSERT_FALSE(r.failed) << to_string(r.status);
  ASSERT_EQ(solver.controls().size(), 80u);
  ASSERT_EQ(solver.states().size(), 81u);
  EXPECT_LT(ee_error(solver, goal), 0.01);
  EXPECT_GT(clearance(solver).to_margin, 0.0);
  const Vec4 limit = robot_control_limit(robot);
  for (const Vec4& u : solver.controls()) EXPECT_TRUE((u.cwiseAbs().array() <= limit.array()).all());
  for (const Vec8& x : solver.states()) {
    EXPECT_GE(x.head<2>().minCoeff(), robot.base_radius);
    EXPECT_LE(x.head<2>().maxCoeff(), kWorld.x() - robot.base_radius);
  }
}

TEST(Ilqr, MultiStartEscapesTheHingeMinimumBehindAWall) {
  // A 0.4 x 1.6 wall between the base and a goal straight ahead: pressed against the wall, the
  // hinge pushes only along its normal and the end effector sits level with the goal, a local
  // minimum that a plain solve cannot leave.
  const RobotParams robot;
  const std::vector<Rect> wall{Rect{Vec2(2.0, 3.0), Vec2(0.4, 1.6)}};
  ArmSolver solver(robot, wall, kWorld, deterministic_settings(), 80);
  Vec8 x0 = robot_start_state(robot);
  x0.head<2>() = Vec2(1.2, 3.0);
  const Vec2 goal(3.4, 3.0);

  solver.solve(x0, goal, 80, {});
  EXPECT_GT(ee_error(solver, goal), 0.5);                // stuck...
  EXPECT_LT(solver.states().back()[rx::kBaseX], 1.8);  // ...behind the wall
  const double stuck_cost = solver.result().cost;

  // The restart gets the stuck plan as its warm start, as a planner would pass it.
  const std::vector<Vec4> stuck_plan = solver.controls();
  MultiStartSettings ms;
  ms.detours = 4;  // +-0.8 m and +-1.6 m: the wall reaches 1.1 m from the line, margin included
  const IlqrResult& r = solver.solve_multistart(x0, goal, 80, stuck_plan, ms);
  ASSERT_FALSE(r.failed);
  EXPECT_NE(r.start_index, 0);
  EXPECT_LT(r.cost, 0.01 * stuck_cost);
  EXPECT_LT(ee_error(solver, goal), 0.01);
  const Clearance c = clearance(solver);
  EXPECT_GT(c.to_rect, robot.base_radius);  // never touches the wall
  EXPECT_GT(c.to_margin, -0.005);           // and at most grazes its soft margin
}

TEST(Ilqr, WarmStartFromTheShiftedPlanConvergesAtOnce) {
  const RobotParams robot;
  ArmSolver solver(robot, paper_obstacles(), kWorld, deterministic_settings(), 80);
  const Vec2 goal(3.0, 1.2);
  Vec8 x = robot_start_state(robot);
  std::vector<Vec4> plan;
  plan.reserve(80);
  reach_guess(robot, x, goal, 80, 0.1, 0.0, plan);
  solver.solve(x, goal, 80, plan);
  ASSERT_TRUE(solver.result().converged);
  // Solving again from the solution: converged with no step.
  plan = solver.controls();
  const IlqrResult& again = solver.solve(x, goal, 80, plan);
  EXPECT_TRUE(again.converged);
  EXPECT_EQ(again.iterations, 0);
  // One tick later (the first control applied), the shifted plan is nearly optimal for the rest.
  x = robot_step(x, plan[0], 0.1);
  shift_plan(plan, 79);
  const IlqrResult& next = solver.solve(x, goal, 79, plan);
  EXPECT_TRUE(next.converged);
  EXPECT_LE(next.iterations, 2);
  EXPECT_LT(ee_error(solver, goal), 0.01);
}

TEST(Ilqr, ShiftPlanDropsTheAppliedControl) {
  std::vector<Vec4> plan{Vec4::Constant(1), Vec4::Constant(2), Vec4::Constant(3)};
  shift_plan(plan, 2);
  ASSERT_EQ(plan.size(), 2u);
  EXPECT_EQ(plan[0], Vec4::Constant(2));
  EXPECT_EQ(plan[1], Vec4::Constant(3));
  shift_plan(plan, 3, ShiftFill::kRepeatLast);
  ASSERT_EQ(plan.size(), 3u);
  EXPECT_EQ(plan[0], Vec4::Constant(3));
  EXPECT_EQ(plan[2], Vec4::Constant(3));
  shift_plan(plan, 4, ShiftFill::kZero);
  ASSERT_EQ(plan.size(), 4u);
  EXPECT_EQ(plan[1], Vec4::Constant(3));
  EXPECT_EQ(plan[2], Vec4::Zero());
  EXPECT_EQ(plan[3], Vec4::Zero());
}

TEST(Ilqr, ReachGuessPutsTheEndEffectorOnTheGoalAtRest) {
  const RobotParams robot;
  Vec8 x0 = robot_start_state(robot);
  x0.segment<4>(rx::kBaseVx) = Vec4(0.2, -0.1, 0.3, -0.2);  // moving at the start
  const Vec2 goal(2.5, 1.5);
  const int N = 60;
  for (const double offset : {0.0, 0.7, -0.7}) {
    std::vector<Vec4> u;
    reach_guess(robot, x0, goal, N, 0.1, offset, u);
    ASSERT_EQ(static_cast<int>(u.size()), N);
    std::vector<Vec8> xs{x0};
    for (const Vec4& ut : u) {
      EXPECT_TRUE((ut.cwiseAbs().array() < robot_control_limit(robot).array()).all());  // not clamped here
      xs.push_back(robot_step(xs.back(), ut, 0.1));
    }
    EXPECT_LT((end_effector(robot, xs.back()) - goal).norm(), 1e-9) << offset;
    EXPECT_LT(xs.back().tail<4>().norm(), 1e-9) << offset;
    if (offset == 0.0) continue;
    // The detour: at mid-horizon the base is `offset` to the left of the line from its start to its
    // final position.
    const Vec2 dir = (xs.back().head<2>() - x0.head<2>()).normalized();
    const Vec2 mid = xs[N / 2].head<2>() - x0.head<2>();
    EXPECT_NEAR(dir.x() * mid.y() - dir.y() * mid.x(), offset, 1e-9);
  }
}

TEST(Ilqr, SameInputsGiveTheSameBits) {
  const RobotParams robot;
  ArmSolver a(robot, paper_obstacles(), kWorld, deterministic_settings(), 80);
  ArmSolver b(robot, paper_obstacles(), kWorld, deterministic_settings(), 80);
  const Vec2 goal(4.6, 3.1);
  a.solve_multistart(robot_start_state(robot), goal, 80, {});
  b.solve(robot_start_state(robot), Vec2(1, 1), 30, {});  // some unrelated history first
  b.solve_multistart(robot_start_state(robot), goal, 80, {});
  ASSERT_EQ(a.controls().size(), b.controls().size());
  for (std::size_t t = 0; t < a.controls().size(); ++t) EXPECT_EQ(a.controls()[t], b.controls()[t]);
  EXPECT_EQ(a.result().cost, b.result().cost);
}

TEST(Ilqr, ReportsFailureAndLimits) {
  const RobotParams robot;
  ArmSolver solver(robot, paper_obstacles(), kWorld, deterministic_settings(), 20);
  Vec8 bad = robot_start_state(robot);
  bad[rx::kTheta1] = std::nan("");
  const IlqrResult& r = solver.solve(bad, Vec2(3, 3), 20, {});
  EXPECT_TRUE(r.failed);
  EXPECT_EQ(r.status, IlqrStatus::kFailed);
  EXPECT_FALSE(r.converged);
  EXPECT_THROW(solver.solve(robot_start_state(robot), Vec2(3, 3), 21, {}), std::invalid_argument);
  EXPECT_THROW(solver.solve(robot_start_state(robot), Vec2(3, 3), 0, {}), std::invalid_argument);

  IlqrSettings capped = deterministic_settings();
  capped.max_iterations = 2;
  ArmSolver short_solver(robot, paper_obstacles(), kWorld, capped, 80);
  const IlqrResult& c = short_solver.solve(robot_start_state(robot), Vec2(3, 3), 80, {});
  EXPECT_EQ(c.status, IlqrStatus::kIterationLimit);
  EXPECT_FALSE(c.failed);
  EXPECT_LT(c.cost, c.initial_cost);

  IlqrSettings timed = deterministic_settings();
  timed.max_solve_time = 1e-12;  // s: expires before the first iteration
  ArmSolver timed_solver(robot, paper_obstacles(), kWorld, timed, 80);
  const IlqrResult& tr = timed_solver.solve(robot_start_state(robot), Vec2(3, 3), 80, {});
  EXPECT_EQ(tr.status, IlqrStatus::kTimeLimit);
  EXPECT_EQ(tr.iterations, 0);
}

}  // namespace
}  // namespace bc
