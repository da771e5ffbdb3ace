// A solve allocates nothing once the solver is built: every buffer is sized for max_horizon in the
// constructor. Counted with a replaced global operator new (this binary only).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "control/arm_solver.hpp"
#include "planning/control/reach_guess.hpp"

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

}  // namespace
}  // namespace bc
