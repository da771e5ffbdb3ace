#pragma once
// A differential-drive (unicycle) base carrying the paper's 2-link planar arm:
//   x = [x_R, y_R, psi, theta1, theta2, v, omega, dtheta1, dtheta2]
//   u = [a, alpha, ddtheta1, ddtheta2]
// psi is the heading, v the forward speed, omega the turning rate; theta1 is measured from the
// heading (the arm turns with the base), theta2 from link 1. The base cannot move sideways, so the
// dynamics are nonlinear. Per tick of dt, semi-implicitly as the holonomic robot's double integrator,
// with the position moved along the heading at the middle of the tick's turn:
//   v' = v + a dt, omega' = omega + alpha dt, dtheta' = dtheta + ddtheta dt,
//   psi' = psi + omega' dt, theta' = theta + dtheta' dt,
//   p' = p + v' dt [cos psi_m, sin psi_m],  psi_m = psi + omega' dt / 2
// (exact for a tick's arc to second order). The engine drives the Box2D base with the same step.
#include "planning/model/arm_robot.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/model/types.hpp"

namespace bc {

// Named indices into the differential robot's state.
namespace dx {
constexpr int kBaseX = 0, kBaseY = 1, kHeading = 2, kTheta1 = 3, kTheta2 = 4;
constexpr int kSpeed = 5, kTurnRate = 6, kDTheta1 = 7, kDTheta2 = 8;
}  // namespace dx

class DifferentialArm {
 public:
  static constexpr int kStates = 9;
  static constexpr int kControls = 4;
  static constexpr int kConfig = 5;             // q = x.head<5>(); the rates are x.tail<4>()
  static constexpr int kTheta2 = dx::kTheta2;
  static constexpr Drive kDrive = Drive::kDifferential;
  static constexpr const char* kName = "differential";
  using State = Eigen::Matrix<double, 9, 1>;
  using Control = Vec4;
  using StateMatrix = Eigen::Matrix<double, 9, 9>;
  using ControlMatrix = Mat4;
  using ControlJacobian = Eigen::Matrix<double, 9, 4>;
  using Config = Eigen::Matrix<double, 5, 1>;

  DifferentialArm() = default;
  DifferentialArm(const RobotParams& params, double dt) : params_(params), dt_(dt) {}

  const RobotParams& params() const { return params_; }
  double dt() const { return dt_; }

  // At rest at the configured start, facing RobotParams::heading.
  State start_state() const;
  // [max_base_accel, max_turn_accel, max_joint_accel, max_joint_accel]: u in [-limit, limit].
  Control control_limit() const;
  Control clamp(const Control& u) const;

  State step(const State& x, const Control& u) const;
  void derivatives(const State& x, const Control& u, StateMatrix& A, ControlJacobian& B) const;

  Vec2 base(const State& x) const { return x.head<2>(); }
  Vec2 base_velocity(const State& x) const;
  double heading(const State& x) const { return x[dx::kHeading]; }
  Vec2 end_effector(const State& x) const;
  Eigen::Matrix<double, 2, kConfig> end_effector_jacobian(const State& x) const;
  EndEffectorHessians<kConfig> end_effector_hessians(const State& x) const;
  ArmLinks<kConfig> arm_links(const State& x) const;

 private:
  RobotParams params_;
  double dt_ = 0.1;
};

}  // namespace bc
