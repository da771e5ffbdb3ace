// Writes the seed corpus of fuzz_planner (planner_replay.hpp's format): for each scene file given,
// one input per planner of the registry, the scene's context as make_planner_context builds it (its
// tick count, which the replay reduces to kMaxTicks) and kMaxInputs ticks of inputs: the balloon from the
// scene's start (or the paper's, for a random start) moved by the robot's model under the true phi,
// observed without noise (position only when the scene's sensor measures that), the robot at rest at
// its start. Not part of the build's targets by default: `cmake --build --preset fuzz --target
// planner_seeds`, then `build/fuzz/tests/fuzz/planner_seeds OUT_DIR assets/scenes/*.yaml`.
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <string>

#include "engine/scene.hpp"
#include "engine/scene_loader.hpp"
#include "planning/model/robot_state.hpp"
#include "planner_replay.hpp"

namespace {

bc::fuzz::Case scene_case(const bc::Scene& scene, std::uint8_t planner) {
  bc::fuzz::Case k;
  k.planner = planner;
  k.drive = scene.robot.drive;
  bc::PlannerContext& c = k.context;
  c.dt = scene.dt;
  c.ticks = scene.ticks();
  c.robot = scene.robot;
  c.wind = bc::make_wind_field(scene);
  c.map = bc::make_balloon_map(scene);
  c.observation_noise = scene.observation_noise;
  c.measures = scene.measures;
  c.phi_told = scene.wind.phi;
  c.phi_noise = scene.wind.phi_noise;
  c.turbulence = scene.wind.turbulence;
  c.catch_radius = scene.catch_radius;
  c.seed = 1;
  c.phi_true = scene.wind.phi;
  const bc::BalloonModel model(c.wind, c.map, c.dt);
  bc::Vec4 z = scene.balloon.start.value_or(bc::Vec4(4.6, 1.2, -0.4, 0.7));
  const bc::RobotState start = bc::robot_start(c.robot);
  for (int t = 0; t < bc::fuzz::kMaxInputs; ++t) {
    bc::fuzz::Case::Input in;
    in.tick_mode = 1;
    in.tick = t;
    in.observation = z;
    if (c.measures == bc::Measurement::kPosition) {
      in.observation.tail<2>().setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    in.robot.head(start.size()) = start;
    in.truth = z;
    k.inputs.push_back(in);
    z = model.step(z, c.phi_true);
  }
  return k;
}

std::string stem(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: planner_seeds OUT_DIR SCENE.yaml...\n");
    return 2;
  }
  const std::string out_dir = argv[1];
  try {
    for (int i = 2; i < argc; ++i) {
      const bc::Scene scene = bc::load_scene(argv[i]);
      const auto names = bc::planner_names();
      for (std::size_t p = 0; p < names.size(); ++p) {
        const std::vector<std::uint8_t> bytes = bc::fuzz::write_case(scene_case(scene, static_cast<std::uint8_t>(p)));
        const std::string path = out_dir + "/" + stem(argv[i]) + "-" + names[p] + ".bin";
        std::ofstream f(path, std::ios::binary);
        f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
        if (!f) throw std::runtime_error(path + ": cannot write");
        // The seed must read back as the scene's case and pass.
        const bc::fuzz::Outcome o = bc::fuzz::replay(bytes.data(), bytes.size());
        std::printf("%s: %zu bytes, %s %s, %s\n", path.c_str(), bytes.size(), o.planner.c_str(),
                    o.drive == bc::Drive::kDifferential ? "differential" : "holonomic",
                    !o.failure.empty() ? o.failure.c_str() : o.refused ? o.refusal.c_str() : "accepted");
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "planner_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
