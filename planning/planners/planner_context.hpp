#pragma once
// What is fixed for an episode and known to the robot (the paper's M, its own model, phi_told): the
// same for every robot model, checked once when a planner is reset (check_context).
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "planning/model/balloon_map.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/model/sensor.hpp"
#include "planning/model/types.hpp"
#include "planning/model/wind_field.hpp"

namespace bc {

// The future of the true balloon from z over `ticks` ticks under the true phi: the oracle's model,
// supplied by the engine (a balloon-only copy of the world) so that planning stays free of Box2D.
// With `path`, it also writes the positions at ticks 0..ticks.
using BalloonRolloutFn = std::function<Vec4(const Vec4& z, int ticks, std::vector<Vec2>* path)>;

// Nothing that belongs to one scene has a silent default: the wind's centre, the world's size and
// the told phi start unset (NaN) and check_context refuses them until they are given.
struct PlannerContext {
  PlannerContext();
  double dt = 0.1;                // s per tick
  int ticks = 80;                 // T: the final tick the goal is predicted for
  RobotParams robot;              // its drive must be the planner's robot model's
  WindField wind;                 // the robot's balloon model, evaluated with phi_told; centre unset
  BalloonMap map;                 // walls and obstacles the balloon bounces off and the wind disperses
                                  // from; world_size unset
  double observation_noise = 0.2; // sigma = noise * |p_base - p_balloon|
  Measurement measures = Measurement::kState;  // what the sensor measures of the balloon
  double phi_told;                // unset (NaN) until given
  double phi_noise = 0.2;         // the told phi's relative standard deviation
  double turbulence = 0.0;        // sigma_w the scene declares (process noise of the model)
  double catch_radius = 0.3;      // m
  std::uint64_t seed = 0;         // for the planner's own random stream (particles)
  // Oracle only: the true phi and the engine's rollout.
  double phi_true = -1.0;
  BalloonRolloutFn rollout;
};

// A context a planner cannot plan with: what() names the field and what was expected.
class PlannerContextError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Throws PlannerContextError for the first field that is out of range: dt and ticks, the robot's
// dimensions and limits and its start (inside the world, clear of the obstacles), the map (world
// size, obstacles inside it and of positive size), the wind's centre and weights, the noises,
// phi_told, the catch radius; `drive` is the planner's robot model's.
void check_context(const PlannerContext& context, Drive drive);

}  // namespace bc
