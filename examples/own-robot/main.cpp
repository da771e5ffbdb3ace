// One episode of the paper's balloon catch, run by a loop of your own: the planners of balloon-catch's
// planning libraries, with this file standing in for your robot. Where your robot has sensors and
// motors, this file has a stand-in world: the balloon moves under planning's own model of it (the
// true phi, no Box2D), it is seen with the paper's noise (sigma = 20 % of the base's distance to it),
// and the robot follows the paper's double integrator.
//
//   own_robot [PLANNER] [SEED]     PLANNER: naive, ekf, ekf-pf (default) or oracle
//
// It prints one line: the planner, the final distance of the end effector to the balloon and
// whether that is a catch (within the catch radius at the last tick, the paper's metric).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "planning/model/balloon_model.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/model/rng.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/planners/planner.hpp"
#include "planning/planners/registry.hpp"

namespace {

// What the robot knows before the episode: the paper's scene (the defaults of PlannerContext, its
// RobotParams and WindField), its 6 m x 6 m world with the wind centred in it, its four obstacles,
// and the phi it is told.
bc::PlannerContext paper_context(double phi_told, std::uint64_t seed) {
  bc::PlannerContext c;
  c.map.world_size = bc::Vec2(6.0, 6.0);
  c.wind.center = bc::Vec2(3.0, 3.0);
  for (const bc::Vec2& o : {bc::Vec2(2, 2), bc::Vec2(4, 2), bc::Vec2(2, 4), bc::Vec2(4, 4)}) {
    c.wind.obstacle_centers.push_back(o);
    c.map.obstacles.push_back(bc::Rect{o, bc::Vec2(0.4, 0.4)});
  }
  c.phi_told = phi_told;
  c.seed = seed;  // the planner's own random stream (the particles)
  return c;
}

}  // namespace

int main(int argc, char** argv) try {
  const std::string name = argc > 1 ? argv[1] : "ekf-pf";
  const std::uint64_t seed = argc > 2 ? std::stoull(argv[2]) : 1;

  // The stand-in world: the true phi, and the noise the robot's sensors would add.
  const double phi_true = -1.0;
  bc::Rng sensor(seed, bc::Stream::kObservation);
  bc::PlannerContext context = paper_context(phi_true + 0.2 * std::abs(phi_true) * sensor.normal(), seed);
  const bc::BalloonModel world(context.wind, context.map, context.dt);
  // Only the oracle may see the future: the true balloon rolled forward under the true phi.
  context.phi_true = phi_true;
  context.rollout = [&world, phi_true](const bc::Vec4& z, int ticks, std::vector<bc::Vec2>* path) {
    bc::Vec4 s = z;
    if (path) path->assign(1, s.head<2>());
    for (int k = 0; k < ticks; ++k) {
      s = world.step(s, phi_true);
      if (path) path->push_back(s.head<2>());
    }
    return s;
  };

  std::unique_ptr<bc::Planner<bc::HolonomicArm>> planner = bc::make_planner<bc::HolonomicArm>(name);
  planner->reset(context);

  bc::Vec4 balloon(4.6, 3.0, 0.0, 1.2);  // the truth, which only the stand-in world holds
  bc::Vec8 robot = bc::robot_start_state(context.robot);
  for (int t = 0; t < context.ticks; ++t) {
    // Sense: the balloon's state plus noise that grows with the distance from the base.
    const double sigma = context.observation_noise * (robot.head<2>() - balloon.head<2>()).norm();
    bc::PlannerInput<bc::HolonomicArm> in;
    in.tick = t;
    for (int i = 0; i < 4; ++i) in.observation[i] = balloon[i] + sigma * sensor.normal();
    in.robot = robot;
    if (planner->needs_truth()) in.truth = balloon;
    // Plan, then act: the command is within the robot's limits; a real robot sends it to its motors.
    const Eigen::Vector4d u = planner->plan(in).command;
    robot = bc::robot_step(robot, bc::clamp_control(context.robot, u), context.dt);
    balloon = world.step(balloon, phi_true);
  }

  const double eps = (bc::end_effector(context.robot, robot) - balloon.head<2>()).norm();
  std::printf("%s: final distance %.3f m, %s\n", planner->name().c_str(), eps,
              eps <= context.catch_radius ? "caught" : "missed");
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "own_robot: %s\n", e.what());
  return 2;
}
