#include "planning/estimation/robot_contact.hpp"

#include <algorithm>
#include <cmath>

#include "internal/gaussian.hpp"

namespace bc {

RobotBodies robot_bodies(const RobotParams& robot, const Vec8& x, const Vec8& x_prev, double dt) {
  const Vec2 base = x.head<2>(), base0 = x_prev.head<2>();
  const Vec2 elbow = elbow_position(robot, x), elbow0 = elbow_position(robot, x_prev);
  const Vec2 grip = gripper_start(robot, x), grip0 = gripper_start(robot, x_prev);
  const double link_radius = 0.5 * kLinkWidth;
  RobotBodies out;
  out.parts[0] = {base, base, (base - base0) / dt, (base - base0) / dt, robot.base_radius};
  out.parts[1] = {base, elbow, (base - base0) / dt, (elbow - elbow0) / dt, link_radius};
  out.parts[2] = {elbow, grip, (elbow - elbow0) / dt, (grip - grip0) / dt, link_radius};
  return out;
}

int apply_robot_contacts(const RobotBodies& bodies, double balloon_radius, double restitution,
                         const RobotContactSettings& settings, Vec4& z, Mat4& P) {
  const double e = restitution;
  int touched = 0;
  for (const MovingCapsule& body : bodies.parts) {
    const Vec2 p = z.head<2>();
    // The closest point of the segment, and the surface's velocity there (linear along it).
    const Vec2 ab = body.b - body.a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 1e-12 ? std::clamp((p - body.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vec2 closest = body.a + s * ab;
    const Vec2 v_body = body.va + s * (body.vb - body.va);
    const Vec2 d = p - closest;
    const double dist = d.norm();
    if (dist < 1e-9) continue;  // the mean on the segment itself: no normal to reflect along
    const Vec2 n = d / dist;
    const Mat2 nnT = n * n.transpose();
    const double c = dist - body.radius - balloon_radius;
    const double var_n = n.dot(P.topLeftCorner<2, 2>() * n);
    if (!(var_n > 0.0) || c > 4.0 * std::sqrt(var_n)) continue;
    const double q = normal_cdf(-c / std::sqrt(var_n));
    const double vn = (z.tail<2>() - v_body).dot(n);
    const double var_vn = n.dot(P.bottomRightCorner<2, 2>() * n);
    P.bottomRightCorner<2, 2>() +=
        settings.velocity_inflation * q * (1.0 + e) * (1.0 + e) * approach_second_moment(vn, var_vn) * nnT;
    if (c < 0.0) {
      ++touched;
      z.head<2>() -= c * n;
      if (vn < 0.0) z.tail<2>() -= (1.0 + e) * vn * n;
      P.topLeftCorner<2, 2>() += settings.position_inflation * c * c * nnT;
    }
  }
  return touched;
}

}  // namespace bc
