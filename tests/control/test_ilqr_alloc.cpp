// A solve allocates nothing once the solver is built: every buffer is sized for max_horizon in the
// constructor. Counted with a replaced global operator new (this binary only).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "control/arm_solver.hpp"
#include "planning/control/reach_guess.hpp"
#include "planning/model/differential_arm.hpp"
#include "planning/control/arm_cost.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// The replacements pair malloc with free; GCC cannot see that through the replaced operator new
// when sanitizers inline it, hence the pragma.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace bc {
namespace {

TEST(IlqrAllocation, SolvesAllocateNothingAfterConstruction) {
  const RobotParams robot;
  std::vector<Rect> obstacles;
  for (const Vec2& c : {Vec2(2.0, 2.0), Vec2(4.0, 2.0), Vec2(2.0, 4.0), Vec2(4.0, 4.0)}) obstacles.push_back(Rect{c, Vec2(0.4, 0.4)});
  IlqrSettings settings;
  settings.max_solve_time = 0.0;
  test::ArmSolver solver(robot, obstacles, Vec2(6.0, 6.0), settings, 80);
  std::vector<Vec4> plan, guess;
  plan.reserve(80);
  guess.reserve(80);
  const std::vector<Vec4> none;
  Vec8 x = robot_start_state(robot);
  const Vec2 goal(3.0, 3.0);

  const long before = g_allocations.load();
  reach_guess(robot, x, goal, 80, 0.1, 0.5, guess);
  solver.solve(x, goal, 80, none);  // the first solve too
  solver.solve(x, goal, 80, guess);
  solver.solve_multistart(x, goal, 80, none);
  for (int t = 0; t < 5; ++t) {  // a few ticks of the shrinking-horizon loop
    plan = solver.controls();    // capacity reserved: a copy, no allocation
    x = robot_step(x, plan[0], 0.1);
    shift_plan(plan, 80 - t - 1);
    solver.solve(x, goal, 80 - t - 1, plan);
  }
  const long during = g_allocations.load() - before;
  EXPECT_EQ(during, 0);
  EXPECT_FALSE(solver.result().failed);
}

// ---------------------------------------------------------------------------------------------
// The same for the differential robot's planner problem (the generic expansion, its own guesses).

TEST(IlqrAllocation, DifferentialSolvesAllocateNothingAfterConstruction) {
  RobotParams p;
  p.drive = Drive::kDifferential;
  const DifferentialArm robot(p, 0.1);
  std::vector<Rect> obstacles;
  for (const Vec2& c : {Vec2(2.0, 2.0), Vec2(4.0, 2.0), Vec2(2.0, 4.0), Vec2(4.0, 4.0)}) obstacles.push_back(Rect{c, Vec2(0.4, 0.4)});
  ArmCostSettings cost_settings;
  cost_settings.w_reach = 10.0;
  constexpr int N = 80;
  ArmCost<DifferentialArm> cost(robot, cost_settings, obstacles, Vec2(6.0, 6.0), N);
  const Vec4 limit = robot.control_limit();
  const Problem<DifferentialArm> problem{robot, cost.cost(), -limit, limit};
  Ilqr<DifferentialArm> solver(problem, IlqrSettings{}, N);
  std::vector<Vec4> plan, guess;
  plan.reserve(N);
  guess.reserve(N);
  std::vector<Vec2> balloon;  // a path crossing the robot's way, for the moving-disc node term
  for (int t = 0; t <= N; ++t) balloon.push_back(Vec2(0.5 + 0.03 * t, 2.5 - 0.02 * t));
  const std::vector<Vec4> none;
  DifferentialArm::State x = robot.start_state();
  const Vec2 goal(3.0, 3.0);

  const long before = g_allocations.load();
  cost.goal().set_goal(goal);
  cost.moving_disc().set(balloon, 0.475, 5000.0, 0.195);
  reach_guess(robot, x, goal, N, 0.5, guess);
  const int first_iterations = solver.solve(x, N, none).iterations;  // the first solve too
  solver.solve(x, N, guess);
  solver.solve_multistart(x, N, none, 3, 5, [&](int i, std::vector<Vec4>& out) {
    reach_guess(robot, x, goal, N, i == 0 ? 0.0 : (i == 1 ? 0.8 : -0.8), out);
  });
  solver.set_max_iterations(30);
  for (int t = 0; t < 5; ++t) {  // a few ticks of the shrinking-horizon loop
    plan = solver.controls();    // capacity reserved: a copy, no allocation
    x = robot.step(x, plan[0]);
    shift_plan(plan, N - t - 1);
    solver.solve(x, N - t - 1, plan);
  }
  const long during = g_allocations.load() - before;
  EXPECT_EQ(during, 0);
  EXPECT_FALSE(solver.result().failed);
  // The solves did work: the one from zero controls iterated (the warm-started ones of the loop may
  // start converged).
  EXPECT_GT(first_iterations, 0);
}

}  // namespace
}  // namespace bc
