// Reusing a planner is as good as making a new one: after reset, an episode gives the same commands
// bit for bit as a fresh planner's and as its own first episode, for every planner and both drives,
// also when another episode (another context, another balloon) ran in between.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "planners/stand_in_loop.hpp"
#include "planning/planners/registry.hpp"

namespace bc {
namespace {

// The first tick whose command differs in any bit, or -1.
template <class Control>
int first_difference(const std::vector<Control>& a, const std::vector<Control>& b) {
  if (a.size() != b.size()) return 0;
  for (std::size_t t = 0; t < a.size(); ++t) {
    if (std::memcmp(a[t].data(), b[t].data(), sizeof(double) * static_cast<std::size_t>(a[t].size())) != 0) {
      return static_cast<int>(t);
    }
  }
  return -1;
}

template <class Robot>
void expect_reuse_is_fresh(Drive drive) {
  using Control = typename Robot::Control;
  const PlannerContext context = stand_in::paper_context(drive, 11);
  const stand_in::Episode episode;
  // Another episode: another seed for the planner's stream and the told phi, another balloon.
  const PlannerContext other_context = stand_in::paper_context(drive, 12, -1.3);
  stand_in::Episode other;
  other.balloon = Vec4(1.3, 4.8, 0.5, -0.2);
  other.seed = 8;

  for (const std::string& name : planner_names()) {
    SCOPED_TRACE(std::string(Robot::kName) + " " + name);
    std::unique_ptr<Planner<Robot>> fresh = make_planner<Robot>(name);
    fresh->reset(context);
    const std::vector<Control> expected = stand_in::run(*fresh, context, episode);

    std::unique_ptr<Planner<Robot>> reused = make_planner<Robot>(name);
    reused->reset(context);
    const std::vector<Control> first = stand_in::run(*reused, context, episode);
    reused->reset(context);
    const std::vector<Control> second = stand_in::run(*reused, context, episode);
    reused->reset(other_context);
    const std::vector<Control> in_between = stand_in::run(*reused, other_context, other);
    reused->reset(context);
    const std::vector<Control> third = stand_in::run(*reused, context, episode);

    ASSERT_EQ(expected.size(), static_cast<std::size_t>(episode.ticks));
    EXPECT_EQ(first_difference(first, expected), -1) << "the first episode of a planner differs from a fresh one's";
    EXPECT_EQ(first_difference(second, expected), -1) << "reset, then the same episode: differs";
    EXPECT_EQ(first_difference(third, expected), -1) << "after another episode, reset: differs";

    // The comparisons could fail: the planner moves the robot, and another episode moves it otherwise.
    double largest = 0.0;
    for (const Control& u : expected) largest = std::max(largest, u.cwiseAbs().maxCoeff());
    EXPECT_GT(largest, 0.1) << "the robot was not moved";
    EXPECT_NE(first_difference(in_between, expected), -1) << "another episode gave the same commands";
  }
}

TEST(PlannerReuse, ResetTwiceGivesTheCommandsOfAFreshPlannerHolonomic) {
  expect_reuse_is_fresh<HolonomicArm>(Drive::kHolonomic);
}

TEST(PlannerReuse, ResetTwiceGivesTheCommandsOfAFreshPlannerDifferential) {
  expect_reuse_is_fresh<DifferentialArm>(Drive::kDifferential);
}

}  // namespace
}  // namespace bc
