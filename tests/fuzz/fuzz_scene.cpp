// libFuzzer target: the scene loader (engine/scene_loader.hpp) on arbitrary bytes.
// Checks, beyond "no crash, no leak, no undefined behaviour" (ASan + UBSan):
// - parse_scene throws nothing but SceneError, whose message is one line naming the source;
// - an accepted scene writes back (scene_to_yaml) to text that parses to the same scene;
// - an accepted scene builds a world that steps without a non-finite state, or throws a one-line
//   bc::SimulationError (a wind too strong for the step; found by this target).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "engine/scene_loader.hpp"
#include "engine/world.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  bc::Scene scene;
  try {
    scene = bc::parse_scene(text, "fuzz.yaml");
  } catch (const bc::SceneError& e) {
    const std::string what = e.what();
    BC_FUZZ_CHECK(what.rfind("fuzz.yaml", 0) == 0);
    BC_FUZZ_CHECK(what.find('\n') == std::string::npos);
    BC_FUZZ_CHECK(e.line >= 0 && e.column >= 0);
    return 0;
  }
  const std::string yaml = bc::scene_to_yaml(scene);
  bc::Scene again;
  try {
    again = bc::parse_scene(yaml, "roundtrip.yaml");
  } catch (const bc::SceneError& e) {
    bc::fuzz::fail("scene_to_yaml wrote a scene parse_scene refuses", e.what());
  }
  BC_FUZZ_CHECK(bc::scene_to_yaml(again) == yaml);
  BC_FUZZ_CHECK(scene.ticks() >= 1);

  // A scene the loader accepts must run, or stop with a SimulationError (one line) when its
  // dynamics leave the numbers: never go on with a non-finite state. Three ticks keep it cheap.
  bc::World world(scene, 1);
  for (int t = 0; t < 3 && !world.done(); ++t) {
    (void)world.observe();
    try {
      world.step(Eigen::Vector4d(1.0, -1.0, 0.5, -0.5));
    } catch (const bc::SimulationError& e) {
      BC_FUZZ_CHECK(std::string(e.what()).find('\n') == std::string::npos);
      return 0;
    }
    BC_FUZZ_CHECK(world.balloon().allFinite());
    BC_FUZZ_CHECK(world.robot().allFinite());
  }
  return 0;
}
