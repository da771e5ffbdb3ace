#pragma once
// Helpers shared by the app tests: a scratch directory per test and synthetic records.
#include <gtest/gtest.h>

#include "scratch_dir.hpp"
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/sim/tick_record.hpp"
#include "engine/scene.hpp"

namespace bc::test {

// `balloon ARGS...` through the command's own entry point, its stdout and stderr captured.
struct CliResult {
  int code;
  std::string out, err;
};
inline CliResult cli(std::vector<std::string> args) {
  args.insert(args.begin(), "balloon");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int code = run_cli(static_cast<int>(args.size()), argv.data());
  return {code, testing::internal::GetCapturedStdout(), testing::internal::GetCapturedStderr()};
}


// A record of the paper scene at tick t with the balloon, robot and overlays at given places.
inline TickRecord synthetic_record(const Scene& scene, int tick) {
  TickRecord r;
  r.tick = tick;
  r.t = tick * scene.dt;
  r.planner = "ekf-pf";
  r.balloon = Vec4(5.0, 5.0, 0.1, -0.2);
  r.observation = Vec4(5.1, 4.8, 0.0, 0.0);
  r.has_estimate = true;
  r.estimate = Vec4(3.0, 1.0, 0.0, 0.0);
  r.cov = Mat4::Identity() * 0.01;
  r.goal = Vec2(1.0, 5.0);
  r.robot = robot_start_state(scene.robot);
  r.ee = end_effector(scene.robot, r.robot);
  r.distance = (r.ee - r.balloon.head<2>()).norm();
  r.phi_told = -1.1;
  r.phi_true = -1.0;
  return r;
}

}  // namespace bc::test
