// The engine's world on its own: how often a free balloon meets the obstacles, the walls and the
// robot over whole random-start episodes with a zero command, and what that costs. A measurement of
// the world's calibration against the reference prototype (about 5 % obstacle and 0 % wall
// episodes in the paper scene, 40 % and 45 % in the gusty one), quoted in docs/engine.md:
//   build/release/bench/bc_bench --benchmark_filter=WorldContactShares
// The shares are the same in every iteration (seeds 1000 onwards: engine/world_stats.hpp); the time is
// Box2D's and the wind's.
#include <benchmark/benchmark.h>

#include <string>

#include "engine/scene.hpp"
#include "engine/world_stats.hpp"

namespace bc::bench {
namespace {

// The paper scene (gusty: 0), or gusty.yaml's: the paper scene with turbulence 0.8 on the balloon (1).
Scene contact_scene(bool gusty) {
  Scene scene = paper_scene();
  if (gusty) {
    scene.name = "gusty";
    scene.wind.turbulence = 0.8;
  }
  return scene;
}

// range(0): the scene, as above; range(1): episodes per iteration. Counters in percent and m/s.
void BM_WorldContactShares(benchmark::State& state) {
  const Scene scene = contact_scene(state.range(0) != 0);
  const int episodes = static_cast<int>(state.range(1));
  ContactShares s;
  for (auto _ : state) {
    s = free_balloon_contact_shares(scene, episodes);
    benchmark::DoNotOptimize(s);
  }
  state.SetLabel(scene.name);
  state.counters["obstacle_pct"] = 100.0 * s.obstacle;
  state.counters["wall_pct"] = 100.0 * s.wall;
  state.counters["robot_pct"] = 100.0 * s.robot;
  state.counters["mean_speed_mps"] = s.mean_speed;
}
BENCHMARK(BM_WorldContactShares)
    ->ArgNames({"gusty", "episodes"})
    ->ArgsProduct({{0, 1}, {200, 2000}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bc::bench
