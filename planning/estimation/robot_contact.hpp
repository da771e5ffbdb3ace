#pragma once
// The robot's own bodies in the balloon's filter. The engine bounces the balloon off the base and
// the links as off a wall that moves (restitution e, no friction); a filter blind to them keeps
// predicting the balloon through the arm that just knocked it, and is most overconfident exactly
// at the catch (NEES ~90 in the ticks after such a contact, docs/estimation.md). The robot knows
// where its bodies are and how fast they move, so the filter can treat them like the map's walls:
// the same remedy as ContactCovariance::kReflect, on a moving surface.
#include <array>

#include "planning/model/holonomic_arm.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/model/types.hpp"

namespace bc {

// A segment a-b swept by a disc of `radius` (the base: a = b), with the velocity of each end.
struct MovingCapsule {
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();
  Vec2 va = Vec2::Zero(), vb = Vec2::Zero();
  double radius = 0.0;
};

// The base disc, link 1, and link 2 up to where its open gripper begins (gripper_start), the links
// kLinkWidth wide as the engine's fixtures, at x, moving from x_prev over one tick of dt.
struct RobotBodies {
  std::array<MovingCapsule, 3> parts;
};
RobotBodies robot_bodies(const RobotParams& robot, const Vec8& x, const Vec8& x_prev, double dt);
inline RobotBodies robot_bodies(const HolonomicArm& robot, const Vec8& x, const Vec8& x_prev) {
  return robot_bodies(robot.params(), x, x_prev, robot.dt());
}
// The same for any arm robot model (arm_robot.hpp).
template <class Robot>
RobotBodies robot_bodies(const Robot& robot, const typename Robot::State& x, const typename Robot::State& x_prev) {
  const auto now = robot.arm_links(x), before = robot.arm_links(x_prev);
  const double dt = robot.dt();
  const double link_radius = 0.5 * kLinkWidth;
  RobotBodies out;
  const Vec2 vb = (now.base - before.base) / dt, ve = (now.elbow - before.elbow) / dt, vh = (now.hand - before.hand) / dt;
  out.parts[0] = {now.base, now.base, vb, vb, robot.params().base_radius};
  out.parts[1] = {now.base, now.elbow, vb, ve, link_radius};
  out.parts[2] = {now.elbow, now.hand, ve, vh, link_radius};
  return out;
}

struct RobotContactSettings {
  double velocity_inflation = 1.0;  // factor on the added velocity noise along the normal
  double position_inflation = 4.0;  // factor on the added position noise, as for the map's walls
};

// The remedy on a predicted balloon state z with covariance P (the top-left 4x4 of the filter's):
// for each body, with c the mean's clearance to it, n the normal, sigma_n the spread along n and
// v_n the mean's normal velocity relative to the body's surface there:
// - the mean penetrates (c < 0): pushed out along n, v_n reflected (v_n -> -e v_n if approaching),
//   and position noise position_inflation c^2 along n (the truth may not have touched);
// - the truth may touch with probability q = Phi(-c / sigma_n): velocity noise
//   q (1 + e)^2 E[min(v_n, 0)^2] along n (the reflection it would get).
// Bodies farther than 4 sigma_n change nothing. Returns how many bodies the mean touched.
int apply_robot_contacts(const RobotBodies& bodies, double balloon_radius, double restitution,
                         const RobotContactSettings& settings, Vec4& z, Mat4& P);

}  // namespace bc
