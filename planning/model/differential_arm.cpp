#include "planning/model/differential_arm.hpp"

#include <algorithm>
#include <cmath>

namespace bc {

namespace {

// The links' absolute angles: alpha1 = psi + theta1, alpha2 = alpha1 + theta2. Both depend on psi and
// theta1 alike, and alpha2 on theta2 too.
struct LinkAngles {
  double a1, a2;
};
LinkAngles link_angles(const DifferentialArm::State& x) {
  const double a1 = x[dx::kHeading] + x[dx::kTheta1];
  return {a1, a1 + x[dx::kTheta2]};
}

}  // namespace

DifferentialArm::State DifferentialArm::start_state() const {
  State x = State::Zero();
  x.head<2>() = params_.base;
  x[dx::kHeading] = params_.heading;
  x[dx::kTheta1] = params_.joints[0];
  x[dx::kTheta2] = params_.joints[1];
  return x;
}

DifferentialArm::Control DifferentialArm::control_limit() const {
  return Control(params_.max_base_accel, params_.max_turn_accel, params_.max_joint_accel, params_.max_joint_accel);
}

DifferentialArm::Control DifferentialArm::clamp(const Control& u) const {
  const Control limit = control_limit();
  return u.cwiseMax(-limit).cwiseMin(limit);
}

DifferentialArm::State DifferentialArm::step(const State& x, const Control& u) const {
  State next;
  next.tail<4>() = x.tail<4>() + dt_ * u;
  // The heading, theta1 and theta2 move with omega', dtheta1' and dtheta2'.
  next.segment<3>(dx::kHeading) = x.segment<3>(dx::kHeading) + dt_ * next.tail<3>();
  const double psi_m = x[dx::kHeading] + 0.5 * dt_ * next[dx::kTurnRate];
  const double travel = dt_ * next[dx::kSpeed];
  next[dx::kBaseX] = x[dx::kBaseX] + travel * std::cos(psi_m);
  next[dx::kBaseY] = x[dx::kBaseY] + travel * std::sin(psi_m);
  return next;
}

void DifferentialArm::derivatives(const State& x, const Control& u, StateMatrix& A, ControlJacobian& B) const {
  const double dt = dt_, dt2 = dt * dt;
  const double v1 = x[dx::kSpeed] + dt * u[0];
  const double w1 = x[dx::kTurnRate] + dt * u[1];
  const double psi_m = x[dx::kHeading] + 0.5 * dt * w1;
  const double c = std::cos(psi_m), s = std::sin(psi_m);
  A.setIdentity();
  B.setZero();
  // The rates: r' = r + dt u.
  for (int i = 0; i < 4; ++i) B(dx::kSpeed + i, i) = dt;
  // The angles: q' = q + dt r' = q + dt r + dt^2 u.
  for (int i = 0; i < 3; ++i) {
    A(dx::kHeading + i, dx::kTurnRate + i) = dt;
    B(dx::kHeading + i, 1 + i) = dt2;
  }
  // The position: p' = p + dt v' [c, s] with v' = v + dt a and psi_m = psi + dt (omega + dt alpha) / 2.
  const Vec2 dir(c, s), turn(-s, c);
  for (int k = 0; k < 2; ++k) {
    A(k, dx::kHeading) = dt * v1 * turn[k];
    A(k, dx::kSpeed) = dt * dir[k];
    A(k, dx::kTurnRate) = 0.5 * dt2 * v1 * turn[k];
    B(k, 0) = dt2 * dir[k];
    B(k, 1) = 0.5 * dt2 * dt * v1 * turn[k];
  }
}

Vec2 DifferentialArm::base_velocity(const State& x) const {
  return x[dx::kSpeed] * Vec2(std::cos(x[dx::kHeading]), std::sin(x[dx::kHeading]));
}

Vec2 DifferentialArm::end_effector(const State& x) const {
  const LinkAngles a = link_angles(x);
  return x.head<2>() + params_.links[0] * Vec2(std::cos(a.a1), std::sin(a.a1)) +
         params_.links[1] * Vec2(std::cos(a.a2), std::sin(a.a2));
}

Eigen::Matrix<double, 2, DifferentialArm::kConfig> DifferentialArm::end_effector_jacobian(const State& x) const {
  const LinkAngles a = link_angles(x);
  const Vec2 p1 = params_.links[0] * Vec2(-std::sin(a.a1), std::cos(a.a1));
  const Vec2 p2 = params_.links[1] * Vec2(-std::sin(a.a2), std::cos(a.a2));
  Eigen::Matrix<double, 2, kConfig> J = Eigen::Matrix<double, 2, kConfig>::Zero();
  J.leftCols<2>().setIdentity();
  J.col(dx::kHeading) = p1 + p2;
  J.col(dx::kTheta1) = p1 + p2;
  J.col(dx::kTheta2) = p2;
  return J;
}

EndEffectorHessians<DifferentialArm::kConfig> DifferentialArm::end_effector_hessians(const State& x) const {
  const LinkAngles a = link_angles(x);
  using Row = Eigen::Matrix<double, kConfig, 1>;
  Row g1 = Row::Zero();  // d alpha1 / d q
  g1[dx::kHeading] = g1[dx::kTheta1] = 1.0;
  Row g2 = g1;  // d alpha2 / d q
  g2[dx::kTheta2] = 1.0;
  const double l1 = params_.links[0], l2 = params_.links[1];
  EndEffectorHessians<kConfig> H;
  // d^2 (l cos alpha) = -l cos alpha g g^T; d^2 (l sin alpha) = -l sin alpha g g^T.
  H.h[0] = -l1 * std::cos(a.a1) * g1 * g1.transpose() - l2 * std::cos(a.a2) * g2 * g2.transpose();
  H.h[1] = -l1 * std::sin(a.a1) * g1 * g1.transpose() - l2 * std::sin(a.a2) * g2 * g2.transpose();
  return H;
}

ArmLinks<DifferentialArm::kConfig> DifferentialArm::arm_links(const State& x) const {
  const LinkAngles a = link_angles(x);
  const Vec2 dir1(std::cos(a.a1), std::sin(a.a1)), dir2(std::cos(a.a2), std::sin(a.a2));
  const Vec2 perp1(-dir1.y(), dir1.x()), perp2(-dir2.y(), dir2.x());
  const double l2 = std::max(params_.links[1] - params_.gripper, 0.0);
  ArmLinks<kConfig> out;
  out.base = x.head<2>();
  out.elbow = out.base + params_.links[0] * dir1;
  out.hand = out.elbow + l2 * dir2;
  out.J_base.leftCols<2>().setIdentity();
  out.J_elbow = out.J_base;
  out.J_elbow.col(dx::kHeading) = params_.links[0] * perp1;
  out.J_elbow.col(dx::kTheta1) = params_.links[0] * perp1;
  out.J_hand = out.J_elbow;
  out.J_hand.col(dx::kHeading) += l2 * perp2;
  out.J_hand.col(dx::kTheta1) += l2 * perp2;
  out.J_hand.col(dx::kTheta2) = l2 * perp2;
  return out;
}

}  // namespace bc
