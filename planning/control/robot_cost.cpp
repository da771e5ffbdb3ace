#include "planning/control/robot_cost.hpp"

#include <algorithm>
#include <cmath>

namespace bc {

namespace {

// Distance to a point or rectangle with its gradient and Hessian (d2 is zero where d is linear).
struct Distance {
  double d = 0.0;
  Vec2 grad = Vec2(1.0, 0.0);
  Mat2 hess = Mat2::Zero();
};

// Below this the direction to a centre is undefined; any unit vector is a valid subgradient.
constexpr double kTinyDistance = 1.0e-12;

Distance distance_to_point(const Vec2& p, const Vec2& c) {
  Distance out;
  const Vec2 diff = p - c;
  out.d = diff.norm();
  if (out.d > kTinyDistance) {
    out.grad = diff / out.d;
    out.hess = (Mat2::Identity() - out.grad * out.grad.transpose()) / out.d;
  }
  return out;
}

// Signed distance to an axis-aligned rectangle: Euclidean outside, minus the depth to the nearest
// face inside.
Distance distance_to_rect(const Vec2& p, const Rect& r) {
  Distance out;
  const Vec2 diff = p - r.center;
  const Vec2 s(diff.x() >= 0.0 ? 1.0 : -1.0, diff.y() >= 0.0 ? 1.0 : -1.0);
  const Vec2 q = diff.cwiseAbs() - 0.5 * r.size;
  if (q.x() > 0.0 && q.y() > 0.0) {  // corner region: distance to the corner point
    out.d = q.norm();
    const Vec2 n = q / out.d;
    out.grad = s.cwiseProduct(n);
    out.hess = (Mat2::Identity() - out.grad * out.grad.transpose()) / out.d;
  } else if (q.x() >= q.y()) {  // the x face nearest (outside beside it, or inside)
    out.d = q.x();
    out.grad = Vec2(s.x(), 0.0);
  } else {
    out.d = q.y();
    out.grad = Vec2(0.0, s.y());
  }
  return out;
}

}  // namespace

RobotCost::RobotCost(const RobotParams& robot, const RobotCostSettings& settings, const std::vector<Rect>& obstacles,
                     const Vec2& world_size)
    : robot_(robot), settings_(settings), obstacles_(obstacles), world_size_(world_size) {
  w_sym_ = settings_.terminal_state_weight + settings_.terminal_state_weight.transpose();
  has_state_term_ = !settings_.terminal_state_weight.isZero(0.0);
}

double RobotCost::obstacle_margin(int i) const {
  const Rect& r = obstacles_[static_cast<std::size_t>(i)];
  const double base = robot_.base_radius + settings_.obstacle_clearance;
  return settings_.obstacle_distance == ObstacleDistance::kCenter ? base + 0.5 * r.size.norm() : base;
}

double RobotCost::obstacle_distance(int i, const Vec2& p) const {
  const Rect& r = obstacles_[static_cast<std::size_t>(i)];
  return settings_.obstacle_distance == ObstacleDistance::kCenter ? (p - r.center).norm()
                                                                   : distance_to_rect(p, r).d;
}

double RobotCost::base_penalty(const Vec2& p) const {
  double value = 0.0;
  if (settings_.w_obstacle > 0.0) {
    for (int i = 0; i < static_cast<int>(obstacles_.size()); ++i) {
      const Rect& r = obstacles_[static_cast<std::size_t>(i)];
      const double margin = obstacle_margin(i);
      // A cheap rejection for the common case of an obstacle far away: either distance is at least
      // the largest per-axis gap (to the rectangle, or to the centre).
      const Vec2 a = (p - r.center).cwiseAbs();
      const Vec2 q = settings_.obstacle_distance == ObstacleDistance::kRectangle ? Vec2(a - 0.5 * r.size) : a;
      if (q.maxCoeff() >= margin) continue;
      const double gap = margin - obstacle_distance(i, p);
      if (gap > 0.0) value += settings_.w_obstacle * gap * gap;
    }
  }
  if (settings_.w_wall > 0.0) {
    const double lo = robot_.base_radius + settings_.wall_clearance;
    for (int k = 0; k < 2; ++k) {
      const double below = lo - p[k], above = p[k] - (world_size_[k] - lo);
      if (below > 0.0) value += settings_.w_wall * below * below;
      if (above > 0.0) value += settings_.w_wall * above * above;
    }
  }
  return value;
}

BasePenalty RobotCost::base_penalty_derivatives(const Vec2& p) const {
  return base_penalty_derivatives(p, settings_.base_hessian);
}

BasePenalty RobotCost::base_penalty_derivatives(const Vec2& p, HessianKind hessian) const {
  BasePenalty out;
  if (settings_.w_obstacle > 0.0) {
    const double w = settings_.w_obstacle;
    for (int i = 0; i < static_cast<int>(obstacles_.size()); ++i) {
      const Rect& r = obstacles_[static_cast<std::size_t>(i)];
      const double margin = obstacle_margin(i);
      const Vec2 a = (p - r.center).cwiseAbs();
      const Vec2 q = settings_.obstacle_distance == ObstacleDistance::kRectangle ? Vec2(a - 0.5 * r.size) : a;
      if (q.maxCoeff() >= margin) continue;  // as in base_penalty
      const Distance dist = settings_.obstacle_distance == ObstacleDistance::kCenter ? distance_to_point(p, r.center)
                                                                                     : distance_to_rect(p, r);
      const double gap = margin - dist.d;
      if (gap <= 0.0) continue;
      out.value += w * gap * gap;
      out.grad -= 2.0 * w * gap * dist.grad;
      out.hess += 2.0 * w * dist.grad * dist.grad.transpose();
      if (hessian == HessianKind::kExact) out.hess -= 2.0 * w * gap * dist.hess;
    }
  }
  if (settings_.w_wall > 0.0) {
    const double w = settings_.w_wall;
    const double lo = robot_.base_radius + settings_.wall_clearance;
    for (int k = 0; k < 2; ++k) {
      const double below = lo - p[k], above = p[k] - (world_size_[k] - lo);
      if (below > 0.0) {
        out.value += w * below * below;
        out.grad[k] -= 2.0 * w * below;
        out.hess(k, k) += 2.0 * w;
      }
      if (above > 0.0) {
        out.value += w * above * above;
        out.grad[k] += 2.0 * w * above;
        out.hess(k, k) += 2.0 * w;
      }
    }
  }
  return out;
}

double RobotCost::running(const Vec8& x, const Vec4& u) const {
  return settings_.lambda_u * u.squaredNorm() + base_penalty(x.head<2>());
}

double RobotCost::terminal(const Vec8& x, const Vec2& goal) const {
  double value = settings_.w_terminal * (end_effector(robot_, x) - goal).squaredNorm() + base_penalty(x.head<2>());
  if (has_state_term_) {
    const Vec8 e = x - settings_.terminal_state_target;
    value += e.dot(settings_.terminal_state_weight * e);
  }
  if (settings_.w_reach > 0.0) {
    const double h = arm_extension(robot_, x[rx::kTheta2]).r - settings_.reach_max;
    if (h > 0.0) value += settings_.w_reach * h * h;
  }
  return value;
}

void RobotCost::terminal_derivatives(const Vec8& x, const Vec2& goal, Vec8& lx, Mat8& lxx) const {
  terminal_derivatives(x, goal, settings_.terminal_hessian, settings_.base_hessian, lx, lxx);
}

void RobotCost::terminal_derivatives(const Vec8& x, const Vec2& goal, HessianKind hessian, Vec8& lx,
                                     Mat8& lxx) const {
  terminal_derivatives(x, goal, hessian, hessian, lx, lxx);
}

void RobotCost::terminal_derivatives(const Vec8& x, const Vec2& goal, HessianKind hessian, HessianKind base_hessian,
                                     Vec8& lx, Mat8& lxx) const {
  lx.setZero();
  lxx.setZero();
  const double w = settings_.w_terminal;
  if (w != 0.0) {
    // FK_E depends on the positions only: its Jacobian lives in the first four columns.
    const Vec2 e = end_effector(robot_, x) - goal;
    const Eigen::Matrix<double, 2, 4> J = end_effector_jacobian(robot_, x).leftCols<4>();
    lx.head<4>() = 2.0 * w * J.transpose() * e;
    lxx.topLeftCorner<4, 4>() = 2.0 * w * J.transpose() * J;
    if (hessian == HessianKind::kExact) {
      const EndEffectorHessian H = end_effector_hessian(robot_, x);
      lxx.block<2, 2>(rx::kTheta1, rx::kTheta1) += 2.0 * w * (e[0] * H.h[0] + e[1] * H.h[1]);
    }
  }
  const BasePenalty b = base_penalty_derivatives(x.head<2>(), base_hessian);
  lx.head<2>() += b.grad;
  lxx.topLeftCorner<2, 2>() += b.hess;
  if (has_state_term_) {
    lx += w_sym_ * (x - settings_.terminal_state_target);
    lxx += w_sym_;
  }
  if (settings_.w_reach > 0.0) {
    // Gauss-Newton in theta2 whatever `hessian` asks: the exact term's -(r - r_max) r'' part is
    // what can make the Hessian indefinite.
    const ArmExtension a = arm_extension(robot_, x[rx::kTheta2]);
    const double h = a.r - settings_.reach_max;
    if (h > 0.0) {
      lx[rx::kTheta2] += 2.0 * settings_.w_reach * h * a.dr;
      lxx(rx::kTheta2, rx::kTheta2) += 2.0 * settings_.w_reach * a.dr * a.dr;
    }
  }
}

ArmExtension arm_extension(const RobotParams& robot, double theta2) {
  const double l1 = robot.links[0], l2 = robot.links[1];
  ArmExtension a;
  a.r = std::sqrt(std::max(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * std::cos(theta2), 0.0));
  // At full fold (r = 0, equal links) the derivative is undefined; 0 is a valid subgradient.
  a.dr = a.r > 1e-12 ? -l1 * l2 * std::sin(theta2) / a.r : 0.0;
  return a;
}

BasePenalty disc_penalty(const Vec2& p, const Vec2& c, double margin, double weight) {
  BasePenalty b;
  const Vec2 d = p - c;
  const double dist = d.norm();
  const double h = margin - dist;
  if (h <= 0.0 || weight == 0.0) return b;
  b.value = weight * h * h;
  // At the centre itself the direction is undefined: push along +x, as any direction would do.
  const Vec2 n = dist > 1e-12 ? Vec2(d / dist) : Vec2(1.0, 0.0);
  b.grad = -2.0 * weight * h * n;
  b.hess = 2.0 * weight * n * n.transpose();
  return b;
}

namespace {

// Adds the hinge of one segment P(s) = a + s (b - a), whose ends have Jacobians Ja, Jb (2x4, in q).
void add_segment_penalty(const Vec2& a, const Vec2& b, const Eigen::Matrix<double, 2, 4>& Ja,
                         const Eigen::Matrix<double, 2, 4>& Jb, const Vec2& c, double margin, double weight,
                         ArmPenalty& out) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((c - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const Vec2 d = a + s * ab - c;
  const double dist = d.norm();
  const double h = margin - dist;
  if (h <= 0.0) return;
  const Vec2 n = dist > 1e-12 ? Vec2(d / dist) : Vec2(1.0, 0.0);
  const Eigen::Matrix<double, 2, 4> J = (1.0 - s) * Ja + s * Jb;
  const Vec4 g = J.transpose() * n;  // d dist / d q
  out.value += weight * h * h;
  out.grad -= 2.0 * weight * h * g;
  out.hess += 2.0 * weight * g * g.transpose();
}

}  // namespace

ArmPenalty arm_disc_penalty(const RobotParams& robot, const Vec8& x, const Vec2& c, double margin, double weight) {
  ArmPenalty out;
  if (weight == 0.0) return out;
  // The arm lies within l1 + l2 of the base: a disc farther than that plus the margin touches neither
  // segment and the penalty is zero, found without the sines and cosines (most nodes of a plan). The
  // 1e-9 m of slack covers the rounding of the segment points.
  const double reach = robot.links[0] + std::max(robot.links[1] - robot.gripper, 0.0) + margin + 1e-9;
  if ((x.head<2>() - c).squaredNorm() > reach * reach) return out;
  const double t1 = x[rx::kTheta1], t12 = x[rx::kTheta1] + x[rx::kTheta2];
  const Vec2 dir1(std::cos(t1), std::sin(t1)), dir12(std::cos(t12), std::sin(t12));
  const Vec2 perp1(-dir1.y(), dir1.x()), perp12(-dir12.y(), dir12.x());
  const Vec2 base = x.head<2>();
  const Vec2 elbow = base + robot.links[0] * dir1;
  const double l2 = std::max(robot.links[1] - robot.gripper, 0.0);
  const Vec2 hand = elbow + l2 * dir12;
  Eigen::Matrix<double, 2, 4> Jbase = Eigen::Matrix<double, 2, 4>::Zero();
  Jbase.leftCols<2>().setIdentity();
  Eigen::Matrix<double, 2, 4> Jelbow = Jbase;
  Jelbow.col(rx::kTheta1) = robot.links[0] * perp1;
  Eigen::Matrix<double, 2, 4> Jhand = Jelbow;
  Jhand.col(rx::kTheta1) += l2 * perp12;
  Jhand.col(rx::kTheta2) = l2 * perp12;
  add_segment_penalty(base, elbow, Jbase, Jelbow, c, margin, weight, out);
  if (l2 > 0.0) add_segment_penalty(elbow, hand, Jelbow, Jhand, c, margin, weight, out);
  return out;
}

}  // namespace bc
