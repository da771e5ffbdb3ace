// libFuzzer target: the planning library's public interface (planning/planners) on arbitrary bytes,
// decoded by planner_replay.hpp into a planner of the registry, a drive, a PlannerContext (every
// field, the robot's and the map's included) and a sequence of PlannerInputs. Checks, beyond "no
// crash, no leak, no undefined behaviour, no hang" (ASan + UBSan, libFuzzer's -timeout):
// - make and reset throw nothing but PlannerContextError, whose message is one line;
// - once reset, every plan returns a finite command within the robot's limits and throws nothing;
// - the oracle asks its rollout for no more ticks than the episode has.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.hpp"
#include "planner_replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bc::fuzz::Outcome out = bc::fuzz::replay(data, size);
  if (!out.failure.empty()) bc::fuzz::fail(out.planner.c_str(), out.failure);
  return 0;
}
