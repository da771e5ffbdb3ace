#pragma once
// The paper's robot (Appendix I) as a model the generic solver and planners take: a holonomic base
// with a 2-link planar arm,
//   x = [x_R, y_R, theta1, theta2, vx_R, vy_R, dtheta1, dtheta2]   (theta1 absolute, theta2 relative)
//   u = [ax_R, ay_R, ddtheta1, ddtheta2]
// moving as the double integrator x(t+1) = A x(t) + B u(t) of robot_model.hpp (A = [I, dt I; 0, I],
// B = [dt^2 I; dt I]). The solver's fast path for this structure is DynamicsExpansion<HolonomicArm>
// (planning/control/double_integrator.hpp).
#include "planning/model/arm_robot.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/model/types.hpp"

namespace bc {

class HolonomicArm {
 public:
  static constexpr int kStates = 8;
  static constexpr int kControls = 4;
  static constexpr int kConfig = 4;             // q = x.head<4>(); the velocities are x.tail<4>()
  static constexpr int kTheta2 = rx::kTheta2;   // the elbow angle: the arm's extension depends on it alone
  static constexpr Drive kDrive = Drive::kHolonomic;
  static constexpr const char* kName = "holonomic";
  using State = Vec8;
  using Control = Vec4;
  using StateMatrix = Mat8;
  using ControlMatrix = Mat4;
  using ControlJacobian = Mat84;  // d x(t+1) / d u
  using Config = Vec4;

  HolonomicArm() = default;
  HolonomicArm(const RobotParams& params, double dt) : params_(params), dt_(dt) {}

  const RobotParams& params() const { return params_; }
  double dt() const { return dt_; }

  // At rest at the configured start.
  State start_state() const { return robot_start_state(params_); }
  // Per-axis limits: u in [-limit, limit].
  Control control_limit() const { return robot_control_limit(params_); }
  Control clamp(const Control& u) const { return clamp_control(params_, u); }

  // x(t+1) = f(x, u) and its Jacobians A = df/dx, B = df/du (constant here).
  State step(const State& x, const Control& u) const { return robot_step(x, u, dt_); }
  void derivatives(const State&, const Control&, StateMatrix& A, ControlJacobian& B) const {
    A = robot_A(dt_);
    B = robot_B(dt_);
  }

  Vec2 base(const State& x) const { return x.head<2>(); }
  Vec2 base_velocity(const State& x) const { return x.segment<2>(rx::kBaseVx); }
  // The heading the renderer draws: none for a holonomic base (its circle does not turn).
  double heading(const State&) const { return 0.0; }
  Vec2 end_effector(const State& x) const { return bc::end_effector(params_, x); }
  // d FK_E / d q (2 x kConfig).
  Eigen::Matrix<double, 2, kConfig> end_effector_jacobian(const State& x) const {
    return bc::end_effector_jacobian(params_, x).leftCols<kConfig>();
  }
  EndEffectorHessians<kConfig> end_effector_hessians(const State& x) const;
  ArmLinks<kConfig> arm_links(const State& x) const;

 private:
  RobotParams params_;
  double dt_ = 0.1;
};

}  // namespace bc
