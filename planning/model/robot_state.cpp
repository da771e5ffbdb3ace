#include "planning/model/robot_state.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace bc {

int robot_state_size(Drive drive) {
  return drive == Drive::kDifferential ? DifferentialArm::kStates : HolonomicArm::kStates;
}

RobotState robot_start(const RobotParams& p) {
  // The start does not depend on the tick length.
  if (p.drive == Drive::kDifferential) return DifferentialArm(p, 1.0).start_state();
  return robot_start_state(p);
}

RobotPose robot_pose(const RobotParams& p, const RobotState& x) {
  if (x.size() != robot_state_size(p.drive)) {
    throw std::invalid_argument("robot_pose: a state of " + std::to_string(x.size()) + " entries (expected " +
                                std::to_string(robot_state_size(p.drive)) + " for this drive)");
  }
  RobotPose pose;
  pose.base = x.head<2>();
  if (p.drive == Drive::kHolonomic) {
    const Vec8 s = x;
    pose.elbow = elbow_position(p, s);
    pose.end_effector = end_effector(p, s);
    pose.link_angle[0] = s[rx::kTheta1];
    pose.link_angle[1] = s[rx::kTheta1] + s[rx::kTheta2];
    return pose;
  }
  // As DifferentialArm::end_effector and arm_links compute them.
  pose.heading = x[dx::kHeading];
  pose.link_angle[0] = x[dx::kHeading] + x[dx::kTheta1];
  pose.link_angle[1] = pose.link_angle[0] + x[dx::kTheta2];
  pose.elbow = pose.base + p.links[0] * Vec2(std::cos(pose.link_angle[0]), std::sin(pose.link_angle[0]));
  pose.end_effector =
      pose.elbow + p.links[1] * Vec2(std::cos(pose.link_angle[1]), std::sin(pose.link_angle[1]));
  return pose;
}

}  // namespace bc
