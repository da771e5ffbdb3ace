#pragma once
// The world's calibration, measured on free balloons: whole random-start episodes with a zero robot
// command, counting the episodes in which the balloon meets the obstacles, the walls and the robot.
// Quoted in docs/engine.md against the reference prototype (bench/bench_world.cpp) and
// bounded loosely by tests/engine/test_world_stats.cpp.
#include <cstdint>

#include "engine/scene.hpp"

namespace bc {

struct ContactShares {
  double obstacle = 0.0, wall = 0.0, robot = 0.0;  // shares of episodes with at least one contact
  double mean_speed = 0.0;                         // m/s, over all ticks of all episodes
};

// Episodes first_seed, first_seed + 1, ... of `scene`, `episodes` of them (at least one).
ContactShares free_balloon_contact_shares(const Scene& scene, int episodes, std::uint64_t first_seed = 1000);

}  // namespace bc
