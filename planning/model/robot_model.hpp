#pragma once
// The robot of the paper (Appendix I): a holonomic base with a 2-link planar arm.
//   x = [x_R, y_R, theta1, theta2, vx_R, vy_R, dtheta1, dtheta2]   (theta1 absolute, theta2 relative)
//   u = [ax_R, ay_R, ddtheta1, ddtheta2]
// Dynamics x(t+1) = A x(t) + B u(t): a double integrator per axis, discretised semi-implicitly
// (v += u dt; q += v dt), which is exactly what Box2D does with a body whose velocity is set to
// v + u dt before its step. So A = [I, dt I; 0, I] and B = [dt^2 I; dt I].
#include "planning/model/types.hpp"

namespace bc {

// How the base moves (the scene's robot.drive).
enum class Drive {
  kHolonomic,     // the paper's: commanded by its x and y accelerations
  kDifferential,  // a unicycle: forward and turning accelerations; it cannot move sideways
};

struct RobotParams {
  Drive drive = Drive::kHolonomic;
  Vec2 base = Vec2(0.5, 0.5);            // start position of the base, m
  Vec2 joints = Vec2(0.785398, 2.8);     // start [theta1 absolute, theta2 relative], rad
  double base_radius = 0.25;             // m
  Vec2 links = Vec2(0.5, 0.5);           // link lengths, m
  double max_base_accel = 2.0;           // |u_i| limit for i = 0, 1, m/s^2
  double max_joint_accel = 6.0;          // |u_i| limit for i = 2, 3, rad/s^2
  // The open gripper at the tip of link 2 (the paper's hollow-square end effector), m: along this
  // last stretch the link has no collision shape, so a caught balloon can sit at the end effector
  // instead of being knocked away by the link that brought it there.
  double gripper = 0.2;
  // A differential base only: its start heading (rad, 0 faces +x) and its turning limit |d omega / dt|
  // (rad/s^2). Its forward acceleration is limited by max_base_accel; theta1 is then measured from
  // the heading (the arm turns with the base).
  double heading = 0.0;
  double max_turn_accel = 6.0;
};

// Width of the links' collision boxes (the engine's fixtures), m. The links only matter for
// contacts with the balloon; the planners keep them clear of it and the filter bounces it off them.
constexpr double kLinkWidth = 0.04;

// The state at rest at the configured start.
Vec8 robot_start_state(const RobotParams& p);

// Per-axis command limits: u in [-u_max, u_max].
Eigen::Vector4d robot_control_limit(const RobotParams& p);
// u clamped per axis to the limits.
Eigen::Vector4d clamp_control(const RobotParams& p, const Eigen::Vector4d& u);

// The linear model's matrices at tick length dt.
Mat8 robot_A(double dt);
Mat84 robot_B(double dt);
// A x + B u, without forming the matrices.
Vec8 robot_step(const Vec8& x, const Eigen::Vector4d& u, double dt);

// Forward kinematics: joint positions and the end effector FK_E(x).
Vec2 elbow_position(const RobotParams& p, const Vec8& x);
Vec2 end_effector(const RobotParams& p, const Vec8& x);
// Where link 2's collision box ends: RobotParams::gripper short of the end effector.
Vec2 gripper_start(const RobotParams& p, const Vec8& x);
// d FK_E / d x (2x8); nonzero only in the position columns.
Mat28 end_effector_jacobian(const RobotParams& p, const Vec8& x);
// Second derivatives of FK_E with respect to (theta1, theta2): H[k] is the Hessian of component k.
struct EndEffectorHessian {
  Mat2 h[2];
};
EndEffectorHessian end_effector_hessian(const RobotParams& p, const Vec8& x);

}  // namespace bc
