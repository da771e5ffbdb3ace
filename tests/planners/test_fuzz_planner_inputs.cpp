// The inputs fuzz_planner (tests/fuzz/fuzz_planner.cpp) found, replayed through the same decoder
// (tests/fuzz/planner_replay.hpp), each with the behaviour it broke checked on its own; and every
// kept input of that fuzzer (its seed corpus and its regressions) replayed with the fuzzer's property.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "fuzz/planner_replay.hpp"
#include "planners/stand_in_loop.hpp"

namespace bc {
namespace {

const std::string kRegressions = std::string(BC_SOURCE_DIR) + "/tests/fuzz/regressions/fuzz_planner/";
const std::string kCorpus = std::string(BC_SOURCE_DIR) + "/tests/fuzz/corpus/fuzz_planner/";

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  EXPECT_TRUE(f) << path;
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

fuzz::Outcome replay_file(const std::string& path) {
  const std::vector<std::uint8_t> bytes = read_bytes(path);
  return fuzz::replay(bytes.data(), bytes.size());
}

// The command at `tick` of a planner freshly reset with the paper's context, the robot at rest at
// its start and the balloon seen at [4.6, 1.2, -0.4, 0.7].
template <class Robot>
Vec4 first_command(const std::string& name, int tick) {
  const PlannerContext c = stand_in::paper_context(Robot::kDrive, 3);
  std::unique_ptr<Planner<Robot>> p = make_planner<Robot>(name);
  p->reset(c);
  PlannerInput<Robot> in;
  in.tick = tick;
  in.observation = Vec4(4.6, 1.2, -0.4, 0.7);
  in.robot = Robot(c.robot, c.dt).start_state();
  if (p->needs_truth()) in.truth = in.observation;
  return p->plan(in).command;
}

// Found by fuzz_planner: naive, differential, at tick -1 of an 8-tick episode asked the solver for a
// horizon of 9 ticks (T - t), beyond its buffers of T, and plan threw std::invalid_argument
// (negative-tick.bin; the other planners alike); at tick INT_MIN, T - t overflowed, undefined
// behaviour that UBSan reported (int-min-tick.bin, minimised). A tick outside 0..T-1 is now planned
// as the nearest of them.
template <class Robot>
void expect_ticks_outside_the_episode_plan_as_the_nearest_tick() {
  const int T = stand_in::paper_context(Robot::kDrive, 3).ticks;
  for (const std::string& name : planner_names()) {
    SCOPED_TRACE(name);
    const Vec4 at_start = first_command<Robot>(name, 0);
    const Vec4 at_end = first_command<Robot>(name, T - 1);
    ASSERT_TRUE(at_start.allFinite() && at_end.allFinite());
    // Different ticks, different horizons: the clamped ticks below are told apart.
    EXPECT_NE(at_start, at_end);
    for (int before : {-1, -50, std::numeric_limits<int>::min()}) EXPECT_EQ(first_command<Robot>(name, before), at_start) << before;
    for (int after : {T, T + 50, std::numeric_limits<int>::max()}) EXPECT_EQ(first_command<Robot>(name, after), at_end) << after;
  }
}

TEST(FuzzPlannerInputs, ATickOutsideTheEpisodeIsPlannedAsTheNearestTickHolonomic) {
  expect_ticks_outside_the_episode_plan_as_the_nearest_tick<HolonomicArm>();
}
TEST(FuzzPlannerInputs, ATickOutsideTheEpisodeIsPlannedAsTheNearestTickDifferential) {
  expect_ticks_outside_the_episode_plan_as_the_nearest_tick<DifferentialArm>();
}

// The input, decoded: naive on a differential robot, an 8-tick context it accepts; the second
// input's tick is -1.
TEST(FuzzPlannerInputs, TheNegativeTickInputPlansEveryTick) {
  const std::vector<std::uint8_t> bytes = read_bytes(kRegressions + "negative-tick.bin");
  const fuzz::Case k = fuzz::read_case(bytes.data(), bytes.size());
  EXPECT_EQ(k.drive, Drive::kDifferential);
  EXPECT_EQ(k.context.ticks, 8);
  ASSERT_EQ(k.inputs.size(), 6u);
  EXPECT_EQ(k.inputs[1].tick, -1);
  const fuzz::Outcome o = fuzz::replay(k);
  EXPECT_EQ(o.planner, "naive");
  EXPECT_FALSE(o.refused) << o.refusal;
  EXPECT_EQ(o.failure, "");
  EXPECT_EQ(o.plans, 6);
}

// The input, decoded: naive on a differential robot, 6 ticks, the first input's tick INT_MIN (the
// next ones follow it, INT_MIN + 1, ...).
TEST(FuzzPlannerInputs, TheIntMinTickInputPlansEveryTickWithoutOverflow) {
  const std::vector<std::uint8_t> bytes = read_bytes(kRegressions + "int-min-tick.bin");
  const fuzz::Case k = fuzz::read_case(bytes.data(), bytes.size());
  EXPECT_EQ(k.drive, Drive::kDifferential);
  EXPECT_EQ(k.context.ticks, 6);
  ASSERT_EQ(k.inputs.size(), 6u);
  EXPECT_EQ(k.inputs[0].tick, std::numeric_limits<int>::min());
  const fuzz::Outcome o = fuzz::replay(k);
  EXPECT_EQ(o.planner, "naive");
  EXPECT_FALSE(o.refused) << o.refusal;
  EXPECT_EQ(o.failure, "");
  EXPECT_EQ(o.plans, 6);
}

// The fuzzer's property on every input kept in the repository (the minimised corpus, seeded from
// the shipped scenes, and the regressions): refused with a one-line PlannerContextError, or every
// plan finite within the limits.
TEST(FuzzPlannerInputs, EveryKeptInputIsRefusedWithAContextErrorOrPlansWithinTheLimits) {
  int files = 0, accepted = 0;
  for (const std::string& dir : {kCorpus, kRegressions}) {
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::string path = entry.path().string();
      const fuzz::Outcome o = replay_file(path);
      EXPECT_EQ(o.failure, "") << path;
      if (o.refused) {
        EXPECT_EQ(o.plans, 0) << path;
        EXPECT_TRUE(o.refusal.rfind("planner context: ", 0) == 0 || o.refusal.rfind("oracle: ", 0) == 0) << o.refusal;
      } else {
        EXPECT_GE(o.plans, 1) << path;
        ++accepted;
      }
      ++files;
    }
  }
  EXPECT_GE(files, 20);
  EXPECT_GE(accepted, 10);
}

}  // namespace
}  // namespace bc
