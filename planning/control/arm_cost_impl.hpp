#pragma once
// The arm cost's templates (arm_cost.hpp). Included by arm_cost.hpp.
#include <algorithm>
#include <cmath>

#include "planning/control/arm_cost.hpp"

namespace bc {

namespace arm_cost_detail {

// Adds the hinge of one segment P(s) = a + s (b - a), whose ends have Jacobians Ja, Jb (2 x NQ).
template <int NQ>
void add_segment_penalty(const Vec2& a, const Vec2& b, const Eigen::Matrix<double, 2, NQ>& Ja,
                         const Eigen::Matrix<double, 2, NQ>& Jb, const Vec2& c, double margin, double weight,
                         ArmPenalty<NQ>& out) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((c - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const Vec2 d = a + s * ab - c;
  const double dist = d.norm();
  const double h = margin - dist;
  if (h <= 0.0) return;
  const Vec2 n = dist > 1e-12 ? Vec2(d / dist) : Vec2(1.0, 0.0);
  const Eigen::Matrix<double, 2, NQ> J = (1.0 - s) * Ja + s * Jb;
  const Eigen::Matrix<double, NQ, 1> g = J.transpose() * n;  // d dist / d q
  out.value += weight * h * h;
  out.grad -= 2.0 * weight * h * g;
  out.hess += 2.0 * weight * g * g.transpose();
}

}  // namespace arm_cost_detail

template <class Robot>
ArmPenalty<Robot::kConfig> arm_disc_penalty(const Robot& robot, const typename Robot::State& x, const Vec2& c,
                                            double margin, double weight) {
  ArmPenalty<Robot::kConfig> out;
  if (weight == 0.0) return out;
  const RobotParams& p = robot.params();
  // The arm lies within l1 + l2 of the base: a disc farther than that plus the margin touches neither
  // segment and the penalty is zero, found without the sines and cosines (most nodes of a plan). The
  // 1e-9 m of slack covers the rounding of the segment points.
  const double l2 = std::max(p.links[1] - p.gripper, 0.0);
  const double reach = p.links[0] + l2 + margin + 1e-9;
  if ((robot.base(x) - c).squaredNorm() > reach * reach) return out;
  const ArmLinks<Robot::kConfig> a = robot.arm_links(x);
  arm_cost_detail::add_segment_penalty(a.base, a.elbow, a.J_base, a.J_elbow, c, margin, weight, out);
  if (l2 > 0.0) arm_cost_detail::add_segment_penalty(a.elbow, a.hand, a.J_elbow, a.J_hand, c, margin, weight, out);
  return out;
}

template <class Robot>
void EndEffectorGoal<Robot>::add_derivatives(int, const State& x, const Control*, Expansion<Robot>& q) const {
  constexpr int NQ = Robot::kConfig;
  const double w = weight_;
  if (w == 0.0) return;
  // FK_E depends on the configuration only: its Jacobian lives in the first kConfig columns.
  const Vec2 e = robot_.end_effector(x) - goal_;
  const Eigen::Matrix<double, 2, NQ> J = robot_.end_effector_jacobian(x);
  const Eigen::Matrix<double, NQ, 1> g = 2.0 * w * J.transpose() * e;
  Eigen::Matrix<double, NQ, NQ> h = 2.0 * w * J.transpose() * J;
  if (hessian_ == HessianKind::kExact) {
    const EndEffectorHessians<NQ> H = robot_.end_effector_hessians(x);
    h += 2.0 * w * (e[0] * H.h[0] + e[1] * H.h[1]);
  }
  q.Qx.template head<NQ>() += g;
  q.Qxx.template topLeftCorner<NQ, NQ>() += h;
}

template <class Robot>
double ArmReach<Robot>::value(int, const State& x, const Control*) const {
  if (weight_ <= 0.0) return 0.0;
  const double h = arm_extension(robot_.params(), x[Robot::kTheta2]).r - reach_max_;
  return h > 0.0 ? weight_ * h * h : 0.0;
}

template <class Robot>
void ArmReach<Robot>::add_derivatives(int, const State& x, const Control*, Expansion<Robot>& q) const {
  if (weight_ <= 0.0) return;
  // Gauss-Newton in theta2 whatever the goal's Hessian kind: the exact term's -(r - r_max) r'' part
  // is what can make the Hessian indefinite.
  const ArmExtension a = arm_extension(robot_.params(), x[Robot::kTheta2]);
  const double h = a.r - reach_max_;
  if (h > 0.0) {
    q.Qx[Robot::kTheta2] += 2.0 * weight_ * h * a.dr;
    q.Qxx(Robot::kTheta2, Robot::kTheta2) += 2.0 * weight_ * a.dr * a.dr;
  }
}

template <class Robot>
MovingDisc<Robot>::MovingDisc(const Robot& robot, int max_nodes)
    : robot_(robot), max_nodes_(static_cast<std::size_t>(std::max(max_nodes, 0))) {
  path_.reserve(max_nodes_);
}

template <class Robot>
void MovingDisc<Robot>::set(const std::vector<Vec2>& path, double margin, double weight, double arm_margin) {
  arm_margin_ = arm_margin;
  path_.assign(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(std::min(path.size(), max_nodes_)));
  margin_ = margin;
  weight_ = weight;
}

template <class Robot>
double MovingDisc<Robot>::value(int t, const State& x, const Control*) const {
  if (static_cast<std::size_t>(t) >= path_.size()) return 0.0;
  const Vec2& c = path_[static_cast<std::size_t>(t)];
  double value = disc_penalty(robot_.base(x), c, margin_, weight_).value;
  if (arm_margin_ > 0.0) value += arm_disc_penalty(robot_, x, c, arm_margin_, weight_).value;
  return value;
}

template <class Robot>
void MovingDisc<Robot>::add_derivatives(int t, const State& x, const Control*, Expansion<Robot>& q) const {
  constexpr int NQ = Robot::kConfig;
  if (static_cast<std::size_t>(t) >= path_.size()) return;
  const Vec2& c = path_[static_cast<std::size_t>(t)];
  const BasePenalty a = disc_penalty(robot_.base(x), c, margin_, weight_);
  q.Qx.template head<2>() += a.grad;
  q.Qxx.template topLeftCorner<2, 2>() += a.hess;
  if (arm_margin_ > 0.0) {
    const ArmPenalty<NQ> arm = arm_disc_penalty(robot_, x, c, arm_margin_, weight_);
    q.Qx.template head<NQ>() += arm.grad;
    q.Qxx.template topLeftCorner<NQ, NQ>() += arm.hess;
  }
}

template <class Robot>
ArmCost<Robot>::ArmCost(const Robot& robot, const ArmCostSettings& settings, const std::vector<Rect>& obstacles,
                        const Vec2& world_size, int max_horizon)
    : settings_(settings),
      hinges_(robot.params().base_radius, settings, obstacles, world_size),
      effort_(settings.lambda_u),
      base_(hinges_),
      goal_(robot, settings.w_terminal, settings.terminal_hessian),
      reach_(robot, settings.w_reach, settings.reach_max),
      disc_(robot, max_horizon + 1) {
  cost_.running = {&effort_, &base_};
  cost_.terminal = {&goal_, &base_, &reach_};
  cost_.nodes = {&disc_};
}

}  // namespace bc
