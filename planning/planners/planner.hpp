#pragma once
// One interface for every planner over any robot model (naive, ekf, ekf-pf, oracle; the registry in
// registry.hpp), after mjpc's Planner: a planner is reset with what the robot knows of an episode,
// then gets what the robot may know each tick and returns its result, the command and what it
// believed and planned (estimate, covariance, particles, goal, planned path) as data for the
// renderer and the log, never drawing. The oracle is a peer of the real planners behind the same
// interface; it alone is handed the truth.
//
// Robot is a robot model (planning/model: HolonomicArm, DifferentialArm): its State and Control
// types are the input's and the result's.
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "planning/model/balloon_map.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/model/sensor.hpp"
#include "planning/model/types.hpp"
#include "planning/model/wind_field.hpp"
#include "planning/planners/planner_context.hpp"

namespace bc {

// What the robot may know at one tick.
template <class Robot>
struct PlannerInput {
  int tick = 0;                     // t, 0..T-1 (one outside is planned as the nearest of them)
  // o(t) = z + noise, or what the sensor measured of it (Measurement::kPosition: [x, y, NaN, NaN]);
  // a part the sensor measures that holds NaN or Inf is rejected.
  Vec4 observation = Vec4::Zero();
  // false: the sensor gave nothing this tick (ObservationLoss: dropout, occlusion), and
  // `observation` is to be ignored (the loop fills it with NaN). That is no fault: a filter predicts
  // without updating, naive holds its last observation. A flag beside the measurement rather than
  // an optional one, so that a planner written before sensors could lose the balloon still
  // compiles and, seeing NaN, refuses the tick as a faulty observation instead of using a number.
  bool observed = true;
  typename Robot::State robot = Robot::State::Zero();  // x(t), fully observed
  std::optional<Vec4> truth;        // z(t): given to the oracle only
};

// What a planner believed and planned at one tick.
struct Belief {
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
  bool fallback = false;          // the command was not finite: replaced by a braking one
  double plan_cost = 0.0;
  // The predicted probability that the episode ends in a catch (d(T) <= catch_radius), from the
  // predictor's particles at T against the planned end effector at T (catch_probability.hpp);
  // none for a planner without a predictor.
  std::optional<double> p_catch;

  // Empties it for the next tick, keeping the vectors' storage (a tick allocates nothing for them).
  void clear();
};

template <class Robot>
struct PlanResult {
  typename Robot::Control command = Robot::Control::Zero();  // u(t), finite and within the limits
  Belief belief;
};

template <class Robot>
class Planner {
 public:
  using State = typename Robot::State;
  using Control = typename Robot::Control;
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  // True for the oracle alone: the loop then hands it the true state.
  virtual bool needs_truth() const { return false; }
  // Starts an episode; drops any state of the previous one. Throws PlannerContextError (naming the
  // field and what was expected) for a context it cannot plan with (check_context, and the drive
  // must be Robot's).
  virtual void reset(const PlannerContext& context) = 0;
  // The result of this tick: valid until the next call. Its command is finite and within the robot's
  // limits whatever the input (a failed solve or a non-finite command falls back to braking, and
  // the belief says so).
  virtual const PlanResult<Robot>& plan(const PlannerInput<Robot>& input) = 0;
};

}  // namespace bc
