#include "planning/control/arm_cost.hpp"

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

BaseHinges::BaseHinges(double base_radius, const ArmCostSettings& settings, const std::vector<Rect>& obstacles,
                       const Vec2& world_size)
    : base_radius_(base_radius), settings_(settings), obstacles_(obstacles), world_size_(world_size) {
  const bool rect = settings_.obstacle_distance == ObstacleDistance::kRectangle;
  for (int i = 0; i < static_cast<int>(obstacles_.size()); ++i) {
    const Rect& r = obstacles_[static_cast<std::size_t>(i)];
    bounds_.push_back({r.center, rect ? Vec2(0.5 * r.size) : Vec2::Zero(), obstacle_margin(i)});
  }
  wall_lo_ = base_radius_ + settings_.wall_clearance;
  wall_hi_ = world_size_ - Vec2::Constant(wall_lo_);
}

double BaseHinges::obstacle_margin(int i) const {
  const Rect& r = obstacles_[static_cast<std::size_t>(i)];
  const double base = base_radius_ + settings_.obstacle_clearance;
  return settings_.obstacle_distance == ObstacleDistance::kCenter ? base + 0.5 * r.size.norm() : base;
}

double BaseHinges::obstacle_distance(int i, const Vec2& p) const {
  const Rect& r = obstacles_[static_cast<std::size_t>(i)];
  return settings_.obstacle_distance == ObstacleDistance::kCenter ? (p - r.center).norm()
                                                                   : distance_to_rect(p, r).d;
}

double BaseHinges::value(const Vec2& p) const {
  double value = 0.0;
  if (settings_.w_obstacle > 0.0) {
    for (int i = 0; i < static_cast<int>(bounds_.size()); ++i) {
      const ObstacleBounds& b = bounds_[static_cast<std::size_t>(i)];
      // A cheap rejection for the common case of an obstacle far away: either distance is at least
      // the largest per-axis gap (to the rectangle, or to the centre; half is zero for the centre,
      // and a - 0 is a, bit for bit).
      const Vec2 q = (p - b.center).cwiseAbs() - b.half;
      if (q.x() >= b.margin || q.y() >= b.margin) continue;
      const double gap = b.margin - obstacle_distance(i, p);
      if (gap > 0.0) value += settings_.w_obstacle * gap * gap;
    }
  }
  if (settings_.w_wall > 0.0) {
    const double lo = wall_lo_;
    for (int k = 0; k < 2; ++k) {
      const double below = lo - p[k], above = p[k] - wall_hi_[k];
      if (below > 0.0) value += settings_.w_wall * below * below;
      if (above > 0.0) value += settings_.w_wall * above * above;
    }
  }
  return value;
}

BasePenalty BaseHinges::derivatives(const Vec2& p) const { return derivatives(p, settings_.base_hessian); }

BasePenalty BaseHinges::derivatives(const Vec2& p, HessianKind hessian) const {
  BasePenalty out;
  if (settings_.w_obstacle > 0.0) {
    const double w = settings_.w_obstacle;
    for (int i = 0; i < static_cast<int>(bounds_.size()); ++i) {
      const Rect& r = obstacles_[static_cast<std::size_t>(i)];
      const ObstacleBounds& b = bounds_[static_cast<std::size_t>(i)];
      const double margin = b.margin;
      const Vec2 q = (p - b.center).cwiseAbs() - b.half;
      if (q.x() >= margin || q.y() >= margin) continue;  // as in value()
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
    const double lo = wall_lo_;
    for (int k = 0; k < 2; ++k) {
      const double below = lo - p[k], above = p[k] - wall_hi_[k];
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

}  // namespace bc
