#pragma once
// One interface for every planner (naive, ekf, ekf-pf, oracle), and a registry by name.
// A planner gets what the robot may know each tick and returns the command for this tick, plus
// debug data (estimate, covariance, particles, goal, planned path) for the renderer: data, never
// drawing. The oracle is a peer of the real planners behind the same interface; it alone is
// handed the truth.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "planning/model/balloon_map.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/model/types.hpp"
#include "planning/model/wind_field.hpp"

namespace bc {

// The future of the true balloon from z over `ticks` ticks under the true phi: the oracle's model,
// supplied by the engine (a balloon-only copy of the world) so that planning stays free of Box2D.
// With `path`, it also writes the positions at ticks 0..ticks.
using BalloonRolloutFn = std::function<Vec4(const Vec4& z, int ticks, std::vector<Vec2>* path)>;

// What is fixed for an episode and known to the robot (the paper's M, its own model, phi_told).
struct PlannerContext {
  double dt = 0.1;                // s per tick
  int ticks = 80;                 // T: the final tick the goal is predicted for
  RobotParams robot;
  WindField wind;                 // the robot's balloon model, evaluated with phi_told
  BalloonMap map;                 // walls and obstacles the balloon bounces off
  double observation_noise = 0.2; // sigma = noise * |p_base - p_balloon|
  double phi_told = -1.0;
  double phi_noise = 0.2;         // the told phi's relative standard deviation
  double turbulence = 0.0;        // sigma_w the scene declares (process noise of the model)
  double catch_radius = 0.3;      // m
  std::uint64_t seed = 0;         // for the planner's own random stream (particles)
  // Oracle only: the true phi and the engine's rollout.
  double phi_true = -1.0;
  BalloonRolloutFn rollout;
};

// Faults a test injects into a planner at one tick (EpisodeOptions::faults, docs/reliability.md),
// so that the real detection and handling paths run. A real run sets none.
struct PlannerFaults {
  bool indefinite_covariance = false;  // the filter's Sigma loses positive definiteness before this tick
  bool nan_goal = false;               // the goal handed to the solver is NaN: the solve fails
};

// What the robot may know at one tick.
struct PlannerInput {
  int tick = 0;                   // t, 0..T-1
  Vec4 observation = Vec4::Zero();  // o(t) = z + noise; may hold NaN or Inf (rejected)
  Vec8 robot = Vec8::Zero();      // x(t), fully observed
  std::optional<Vec4> truth;      // z(t): given to the oracle only
  PlannerFaults faults;           // test hook; all false in a real run
};

// Debug data for the renderer and the log.
struct PlanDebug {
  bool has_estimate = false;
  Vec4 estimate = Vec4::Zero();   // z_hat(t)
  Mat4 cov = Mat4::Zero();        // Sigma(t)
  Vec2 goal = Vec2::Zero();       // where the end effector is sent at T
  Mat2 goal_cov = Mat2::Zero();   // spread of the predicted goal
  std::vector<Vec2> particles;    // final positions of the predictor's particles (may be empty)
  std::vector<Vec2> ee_path;      // planned end-effector positions, t+1..T
  double nis = 0.0;               // normalised innovation squared of this tick's update
  bool observation_rejected = false;
  int covariance_repairs = 0;     // this tick's repairs of a Sigma that was not positive definite
  int solver_iterations = 0;
  bool solver_converged = true;
  bool solver_failed = false;     // the solve failed (non-finite cost, regularisation beyond its cap):
                                  // the previous plan, shifted, was kept (with none, a braking one)
  double plan_cost = 0.0;
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  // True for the oracle alone: the loop then hands it the true state.
  virtual bool needs_truth() const { return false; }
  // Starts an episode; drops any state of the previous one.
  virtual void reset(const PlannerContext& context) = 0;
  // The command u(t) for this tick, within the robot's limits.
  virtual Eigen::Vector4d plan(const PlannerInput& input, PlanDebug& debug) = 0;
};

// The registered names, in the evaluation's order: naive, ekf, ekf-pf, oracle.
const std::vector<std::string>& planner_names();
// The planner of that name; throws std::invalid_argument listing the known names if unknown.
std::unique_ptr<Planner> make_planner(const std::string& name);

}  // namespace bc
