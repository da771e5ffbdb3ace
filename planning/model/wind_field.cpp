#include "planning/model/wind_field.hpp"

#include <algorithm>
#include <cmath>

namespace bc {
namespace {

double sign(double v) { return (v > 0.0) - (v < 0.0); }

// r2 floored at the softening, and whether the floor is active (then r2 is locally constant).
struct Radius2 {
  double r2;
  bool floored;
};
Radius2 floored_r2(const Vec2& d, double softening) {
  const double r2 = d.squaredNorm();
  return r2 < softening ? Radius2{softening, true} : Radius2{r2, false};
}

// d F_circular / d p at offset d.
Mat2 circular_jacobian(const Vec2& d, double softening) {
  const Radius2 r = floored_r2(d, softening);
  const double inv = 1.0 / std::sqrt(r.r2);
  Mat2 J;
  J << 0.0, -inv, inv, 0.0;
  if (!r.floored) {
    const double inv3 = inv / r.r2;  // r2^(-3/2)
    // F = [-y, x] r2^(-1/2); d r2^(-1/2) / d p = -r2^(-3/2) [x, y]
    J(0, 0) += d.y() * d.x() * inv3;
    J(0, 1) += d.y() * d.y() * inv3;
    J(1, 0) += -d.x() * d.x() * inv3;
    J(1, 1) += -d.x() * d.y() * inv3;
  }
  return J;
}

// d F_disperse / d p at offset d.
Mat2 disperse_jacobian(const Vec2& d, double softening) {
  const Radius2 r = floored_r2(d, softening);
  const double inv = 1.0 / r.r2;
  Mat2 J = inv * Mat2::Identity();
  if (!r.floored) J -= 2.0 * inv * inv * d * d.transpose();
  return J;
}

Mat2 friction_jacobian(const Vec2& v, double mu, FrictionLaw law) {
  Mat2 J = Mat2::Zero();
  if (law == FrictionLaw::kPaper) {
    // a_i = -mu (vx^2 + vy^2) sign(v_i)
    const Vec2 s(sign(v.x()), sign(v.y()));
    J = -2.0 * mu * s * v.transpose();
  } else {
    // a = -mu |v| v; d/dv = -mu (|v| I + v v^T / |v|)
    const double speed = v.norm();
    if (speed > 0.0) J = -mu * (speed * Mat2::Identity() + v * v.transpose() / speed);
  }
  return J;
}

}  // namespace

// Both fields multiply by a reciprocal rather than divide per component: one division where there
// were two, and the particles' batch step (balloon_model.cpp) is bound by the divider.
Vec2 field_circular(const Vec2& d, double softening) {
  const double inv = 1.0 / std::sqrt(floored_r2(d, softening).r2);
  return Vec2(-d.y() * inv, d.x() * inv);
}

Vec2 field_central(const Vec2& d) { return -d; }

Vec2 field_disperse(const Vec2& d, double softening) {
  const double inv = 1.0 / floored_r2(d, softening).r2;
  return Vec2(d.x() * inv, d.y() * inv);
}

Vec2 friction_accel(const Vec2& v, double mu, FrictionLaw law) {
  if (law == FrictionLaw::kPaper) {
    return -mu * v.squaredNorm() * Vec2(sign(v.x()), sign(v.y()));
  }
  return -mu * v.norm() * v;
}

Vec2 wind_base_accel(const WindField& f, const std::vector<Rect>& obstacles, double phi, const Vec2& p) {
  const Vec2 dc = p - f.center;
  Vec2 disperse = Vec2::Zero();
  for (const Rect& o : obstacles) disperse += field_disperse(p - o.center, f.softening);
  return phi * f.w_circular * field_circular(dc, f.softening) + f.w_central * field_central(dc) +
         f.w_obstacles * disperse;
}

Vec2 wind_accel(const WindField& f, const std::vector<Rect>& obstacles, double phi, const Vec4& z) {
  return wind_base_accel(f, obstacles, phi, z.head<2>()) + friction_accel(z.tail<2>(), f.friction, f.friction_law);
}

WindJacobian wind_accel_jacobian(const WindField& f, const std::vector<Rect>& obstacles, double phi,
                                 const Vec4& z) {
  const Vec2 p = z.head<2>();
  const Vec2 dc = p - f.center;
  Mat2 dp = phi * f.w_circular * circular_jacobian(dc, f.softening) - f.w_central * Mat2::Identity();
  for (const Rect& o : obstacles) dp += f.w_obstacles * disperse_jacobian(p - o.center, f.softening);
  WindJacobian J;
  J.dz.leftCols<2>() = dp;
  J.dz.rightCols<2>() = friction_jacobian(z.tail<2>(), f.friction, f.friction_law);
  J.dphi = f.w_circular * field_circular(dc, f.softening);
  return J;
}

}  // namespace bc
