#include "planning/model/robot_model.hpp"

#include <cmath>

namespace bc {

Vec8 robot_start_state(const RobotParams& p) {
  Vec8 x = Vec8::Zero();
  x.head<2>() = p.base;
  x.segment<2>(rx::kTheta1) = p.joints;
  return x;
}

Eigen::Vector4d robot_control_limit(const RobotParams& p) {
  return Eigen::Vector4d(p.max_base_accel, p.max_base_accel, p.max_joint_accel, p.max_joint_accel);
}

Eigen::Vector4d clamp_control(const RobotParams& p, const Eigen::Vector4d& u) {
  const Eigen::Vector4d lim = robot_control_limit(p);
  return u.cwiseMax(-lim).cwiseMin(lim);
}

Mat8 robot_A(double dt) {
  Mat8 A = Mat8::Identity();
  A.topRightCorner<4, 4>() = dt * Eigen::Matrix4d::Identity();
  return A;
}

Mat84 robot_B(double dt) {
  Mat84 B;
  B.topRows<4>() = dt * dt * Eigen::Matrix4d::Identity();
  B.bottomRows<4>() = dt * Eigen::Matrix4d::Identity();
  return B;
}

Vec8 robot_step(const Vec8& x, const Eigen::Vector4d& u, double dt) {
  Vec8 next;
  next.tail<4>() = x.tail<4>() + dt * u;
  next.head<4>() = x.head<4>() + dt * next.tail<4>();
  return next;
}

Vec2 elbow_position(const RobotParams& p, const Vec8& x) {
  const double t1 = x[rx::kTheta1];
  return x.head<2>() + p.links[0] * Vec2(std::cos(t1), std::sin(t1));
}

Vec2 end_effector(const RobotParams& p, const Vec8& x) {
  const double t12 = x[rx::kTheta1] + x[rx::kTheta2];
  return elbow_position(p, x) + p.links[1] * Vec2(std::cos(t12), std::sin(t12));
}

Vec2 gripper_start(const RobotParams& p, const Vec8& x) {
  const Vec2 elbow = elbow_position(p, x);
  const Vec2 tip = end_effector(p, x);
  return elbow + (tip - elbow) * ((p.links[1] - p.gripper) / p.links[1]);
}

Mat28 end_effector_jacobian(const RobotParams& p, const Vec8& x) {
  const double t1 = x[rx::kTheta1], t12 = x[rx::kTheta1] + x[rx::kTheta2];
  const double l1 = p.links[0], l2 = p.links[1];
  Mat28 J = Mat28::Zero();
  J(0, rx::kBaseX) = 1.0;
  J(1, rx::kBaseY) = 1.0;
  J(0, rx::kTheta1) = -l1 * std::sin(t1) - l2 * std::sin(t12);
  J(1, rx::kTheta1) = l1 * std::cos(t1) + l2 * std::cos(t12);
  J(0, rx::kTheta2) = -l2 * std::sin(t12);
  J(1, rx::kTheta2) = l2 * std::cos(t12);
  return J;
}

EndEffectorHessian end_effector_hessian(const RobotParams& p, const Vec8& x) {
  const double t1 = x[rx::kTheta1], t12 = x[rx::kTheta1] + x[rx::kTheta2];
  const double l1 = p.links[0], l2 = p.links[1];
  const double c1 = std::cos(t1), s1 = std::sin(t1), c12 = std::cos(t12), s12 = std::sin(t12);
  EndEffectorHessian H;
  // x component: -l1 c1 - l2 c12 on (1,1); -l2 c12 elsewhere.
  H.h[0] << -l1 * c1 - l2 * c12, -l2 * c12, -l2 * c12, -l2 * c12;
  H.h[1] << -l1 * s1 - l2 * s12, -l2 * s12, -l2 * s12, -l2 * s12;
  return H;
}

}  // namespace bc
