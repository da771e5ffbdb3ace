#pragma once
// The state of either shipped robot in one type, for those that serve both drives (the engine's
// world, the loop's records, the log, the renderer): HolonomicArm's 8 entries or DifferentialArm's 9,
// by the drive, in storage of fixed capacity, so that holding, copying and resizing it never touches
// the heap. A planner takes its robot model's fixed-size State; converting to and from it is a copy.
#include <Eigen/Core>

#include "planning/model/differential_arm.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/model/types.hpp"

namespace bc {

constexpr int kMaxRobotStates = DifferentialArm::kStates;
using RobotState = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxRobotStates, 1>;

// The size of a drive's state: HolonomicArm::kStates (8) or DifferentialArm::kStates (9).
int robot_state_size(Drive drive);

// At rest at the configured start (robot_start_state, or DifferentialArm::start_state).
RobotState robot_start(const RobotParams& p);

// Where the robot's bodies are in state x: what the engine places its link bodies by and the
// renderer draws. The links' absolute angles are theta1 and theta1 + theta2 for a holonomic base,
// heading + theta1 and heading + theta1 + theta2 for a differential one.
struct RobotPose {
  Vec2 base = Vec2::Zero();
  Vec2 elbow = Vec2::Zero();
  Vec2 end_effector = Vec2::Zero();  // FK_E(x)
  double heading = 0.0;              // the base's heading; 0 for a holonomic base (its circle does not turn)
  double link_angle[2] = {0.0, 0.0};
};
// Throws std::invalid_argument when x's size is not p.drive's.
RobotPose robot_pose(const RobotParams& p, const RobotState& x);

// Calls f with the model of p's drive (HolonomicArm or DifferentialArm, at tick length dt) and
// returns what it returns: the one place that turns the drive into a model type.
template <class F>
decltype(auto) with_robot_model(const RobotParams& p, double dt, F&& f) {
  if (p.drive == Drive::kDifferential) return f(DifferentialArm(p, dt));
  return f(HolonomicArm(p, dt));
}

}  // namespace bc
