#pragma once
// A stand-in for the episode loop (app/sim), for planner tests of either robot model: the paper's
// scene as a planner sees it (PlannerContext), and an episode in which the balloon moves under the
// true phi by the robot's own balloon model (no Box2D), is observed with the paper's noise from a
// seeded stream, and the robot moves by its model's step(). Same inputs, same bits.
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/scene.hpp"
#include "planning/model/balloon_model.hpp"
#include "planning/model/rng.hpp"
#include "planning/planners/planner.hpp"

namespace bc {
namespace stand_in {

// The paper scene's context for a planner of `drive`, its oracle rolling the balloon through
// BalloonModel under phi_true.
inline PlannerContext paper_context(Drive drive, std::uint64_t seed, double phi_true = -1.0) {
  const Scene scene = paper_scene();
  PlannerContext c;
  c.dt = scene.dt;
  c.ticks = scene.ticks();
  c.robot = scene.robot;
  c.robot.drive = drive;
  c.wind = make_wind_field(scene);
  c.map = make_balloon_map(scene);
  c.observation_noise = scene.observation_noise;
  Rng told(seed, Stream::kPhiTold);
  c.phi_told = told.normal(phi_true, scene.wind.phi_noise * std::abs(phi_true));
  c.phi_noise = scene.wind.phi_noise;
  c.turbulence = scene.wind.turbulence;
  c.catch_radius = scene.catch_radius;
  c.seed = seed;
  c.phi_true = phi_true;
  const BalloonModel truth(c.wind, c.map, c.dt);
  c.rollout = [truth, phi_true](const Vec4& z0, int ticks, std::vector<Vec2>* path) {
    Vec4 z = z0;
    if (path) {
      path->clear();
      path->push_back(z.head<2>());
    }
    for (int k = 0; k < ticks; ++k) {
      z = truth.step(z, phi_true);
      if (path) path->push_back(z.head<2>());
    }
    return z;
  };
  return c;
}

struct Episode {
  Vec4 balloon = Vec4(4.6, 1.2, -0.4, 0.7);  // the balloon's start, [x, y, vx, vy]
  int ticks = 25;
  std::uint64_t seed = 7;                    // of the observation noise
};

// The commands a planner (already reset with `c`) gives over the episode.
template <class Robot>
std::vector<typename Robot::Control> run(Planner<Robot>& planner, const PlannerContext& c, const Episode& e) {
  const Robot robot(c.robot, c.dt);
  const BalloonModel truth(c.wind, c.map, c.dt);
  Rng noise(e.seed, Stream::kObservation);
  typename Robot::State x = robot.start_state();
  Vec4 z = e.balloon;
  std::vector<typename Robot::Control> commands;
  for (int t = 0; t < e.ticks; ++t) {
    PlannerInput<Robot> in;
    in.tick = t;
    const double sigma = c.observation_noise * (robot.base(x) - z.head<2>()).norm();
    for (int i = 0; i < 4; ++i) in.observation[i] = z[i] + sigma * noise.normal();
    in.robot = x;
    if (planner.needs_truth()) in.truth = z;
    const typename Robot::Control u = planner.plan(in).command;
    commands.push_back(u);
    x = robot.step(x, u);
    z = truth.step(z, c.phi_true);
  }
  return commands;
}

}  // namespace stand_in
}  // namespace bc
