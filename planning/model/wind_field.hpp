#pragma once
// The balloon's wind field, paper Appendix II: a = a0 + a_f with
//   a0 = phi * w_circular * F_circular(p - c) + w_central * F_central(p - c)
//        + w_obstacles * sum_i F_disperse(p - o_i),
//   F_circular(x, y) = [-y, x] / sqrt(r2),  F_central(x, y) = [-x, -y],  F_disperse(x, y) = [x, y] / r2,
// r2 = x^2 + y^2 floored at `softening`, and friction a_f by one of two laws (FrictionLaw).
// The o_i are the centres of the map's obstacle rectangles, handed to every function below by its
// caller (the balloon model, the engine's world): the field holds no list of them, so the obstacles
// the balloon bounces off and the ones the wind disperses from are one list and cannot disagree.
// Every obstacle disperses, whether or not the balloon collides with it.
//
// Written once, as pure functions: the engine pushes the true balloon with it (true phi) and the
// planners use it as the robot's model of the balloon (told phi). Two copies would drift apart.
#include <vector>

#include "planning/model/types.hpp"

namespace bc {

enum class FrictionLaw {
  kPaper,      // as printed in Appendix II: a_f = -mu (vx^2 + vy^2) [sign(vx), sign(vy)]
  kQuadratic,  // isotropic drag: a_f = -mu |v| v
};

// Parameters of the field; phi is passed apart since the truth and the robot's belief differ, and the
// obstacles since they belong to the map.
struct WindField {
  Vec2 center = Vec2(3.0, 3.0);      // c, m
  double w_circular = 1.0;           // lambda_circular
  double w_central = 1.2;            // lambda_central, 1/s^2
  double w_obstacles = 1.2;          // lambda_obstacles, m^2/s^2
  double friction = 0.3;             // mu, 1/m
  FrictionLaw friction_law = FrictionLaw::kPaper;
  double softening = 1.0e-4;         // m^2, floor on r^2 in F_circular and F_disperse
};

// The unit fields at offset d from their centre (r2 floored at softening where it divides).
Vec2 field_circular(const Vec2& d, double softening);
Vec2 field_central(const Vec2& d);
Vec2 field_disperse(const Vec2& d, double softening);
// Friction acceleration at velocity v.
Vec2 friction_accel(const Vec2& v, double mu, FrictionLaw law);

// a0: the acceleration the wind alone gives at position p, dispersed from the obstacles' centres.
Vec2 wind_base_accel(const WindField& field, const std::vector<Rect>& obstacles, double phi, const Vec2& p);
// a = a0 + a_f at balloon state z = [x, y, vx, vy].
Vec2 wind_accel(const WindField& field, const std::vector<Rect>& obstacles, double phi, const Vec4& z);

// Analytic derivatives of a(z): d a / d z (2x4) and d a / d phi (2).
// sign() is taken as constant (its derivative is zero away from v = 0), as is the softening floor.
struct WindJacobian {
  Mat24 dz = Mat24::Zero();
  Vec2 dphi = Vec2::Zero();
};
WindJacobian wind_accel_jacobian(const WindField& field, const std::vector<Rect>& obstacles, double phi,
                                 const Vec4& z);

}  // namespace bc
