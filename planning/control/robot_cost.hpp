#pragma once
// The robot's planning cost (docs/method.md):
//   J = sum_{t<N} [ lambda_u ||u_t||^2 + b(p_R(x_t)) ] + w_T ||goal - FK_E(x_N)||^2 + b(p_R(x_N))
//       + (x_N - x*)^T W (x_N - x*) + w_reach max(0, r(theta2_N) - reach_max)^2
// where b is a repulsive penalty on the base position p_R: a squared hinge per obstacle,
// w_obs max(0, margin - dist(p_R, obstacle))^2, plus a squared hinge keeping the base inside the walls.
// The paper's running loss sum_obs ||p_R - p_obs||^2 would, minimised, pull the base towards the
// obstacles (its minimum is their mean); the hinge only pushes, and only near an obstacle.
// r(theta2) = |FK_E - p_R| is the arm's extension: the last term ends the plan with the base near
// the end effector (the planners' reason: the observation noise grows with the base's distance).
// A pure, const model: it holds the map and the weights and computes values and derivatives.
#include <vector>

#include "planning/model/robot_model.hpp"
#include "planning/model/types.hpp"

namespace bc {

// How the base's distance to an obstacle is measured.
enum class ObstacleDistance {
  // To the nearest point of the rectangle (signed: negative inside). margin = base_radius +
  // obstacle_clearance. Exact for any rectangle; the hinge is C1, its Hessian jumps between the
  // face and the corner regions.
  kRectangle,
  // To the rectangle's centre (the prototype's). margin = base_radius + half diagonal +
  // obstacle_clearance: a circle around the rectangle, conservative along the faces.
  kCenter,
};

// Second derivatives used by the solver.
enum class HessianKind {
  // Drop the terms that carry the residual times a curvature (r * d2 FK, (margin - d) * d2 d): the
  // Hessian stays positive semi-definite, so Quu stays positive definite without regularisation.
  kGaussNewton,
  // The exact Hessian (indefinite in places; Levenberg-Marquardt regularisation then steps in).
  kExact,
};

struct RobotCostSettings {
  double lambda_u = 1.0e-3;          // weight of ||u||^2 per tick, 1 / (m/s^2)^2 (rad/s^2 for joints)
  double w_terminal = 100.0;         // w_T, weight of ||goal - FK_E(x_N)||^2, 1/m^2
  double w_obstacle = 5000.0;        // w_obs, weight of the squared obstacle hinge per tick, 1/m^2
  double obstacle_clearance = 0.05;  // m, added to the contact distance to form the hinge's margin
  ObstacleDistance obstacle_distance = ObstacleDistance::kRectangle;
  double w_wall = 5000.0;            // weight of the squared wall hinge per tick, 1/m^2; 0 disables
  double wall_clearance = 0.05;      // m: the base centre is kept in [r + c, size - r - c] per axis
  HessianKind terminal_hessian = HessianKind::kGaussNewton;  // of the FK terminal term
  HessianKind base_hessian = HessianKind::kGaussNewton;      // of the obstacle and wall hinges
  // Optional quadratic terminal state cost (x_N - x*)^T W (x_N - x*), zero by default. Put weights on
  // the velocity diagonal for a terminal velocity cost; a full W gives the linear-quadratic problem
  // the tests compare with a Riccati solve. W is used symmetrised.
  // Optional terminal hinge on the arm's extension r = |FK_E(x_N) - p_R(x_N)|, a function of theta2
  // alone: w_reach max(0, r - reach_max)^2. Zero by default; the planners set it (GoalReacher).
  double w_reach = 0.0;              // 1/m^2
  double reach_max = 0.6;            // m
  Mat8 terminal_state_weight = Mat8::Zero();  // units of 1/(unit of x)^2
  Vec8 terminal_state_target = Vec8::Zero();  // x*
};

// Value, gradient and Hessian of the base penalty b(p) at one base position.
struct BasePenalty {
  double value = 0.0;
  Vec2 grad = Vec2::Zero();
  Mat2 hess = Mat2::Zero();
};

// A squared hinge keeping the base centre p at least `margin` from a point c (e.g. the balloon's
// predicted position at that tick): weight * max(0, margin - |p - c|)^2, with its gradient and
// Gauss-Newton Hessian 2 weight (p - c)(p - c)^T / |p - c|^2 (positive semi-definite).
BasePenalty disc_penalty(const Vec2& p, const Vec2& c, double margin, double weight);

// The arm's extension r(theta2) = |FK_E - p_R| = sqrt(l1^2 + l2^2 + 2 l1 l2 cos theta2) and dr/dtheta2.
struct ArmExtension {
  double r = 0.0;
  double dr = 0.0;
};
ArmExtension arm_extension(const RobotParams& robot, double theta2);

// The same hinge on the arm: keeps each colliding link segment (link 1 from the base to the elbow;
// link 2 from the elbow to where its open gripper begins, RobotParams::gripper) at least `margin`
// from c. Gradient and Gauss-Newton Hessian in q = [x_R, y_R, theta1, theta2]; the closest point of
// each segment is held fixed in the derivative (exact where it is interior: the distance is
// stationary there).
struct ArmPenalty {
  double value = 0.0;
  Vec4 grad = Vec4::Zero();
  Mat4 hess = Mat4::Zero();
};
ArmPenalty arm_disc_penalty(const RobotParams& robot, const Vec8& x, const Vec2& c, double margin, double weight);

class RobotCost {
 public:
  // Copies the obstacles once; world_size is the world rectangle [0, w] x [0, h], m.
  RobotCost(const RobotParams& robot, const RobotCostSettings& settings, const std::vector<Rect>& obstacles,
            const Vec2& world_size);

  const RobotParams& robot() const { return robot_; }
  const RobotCostSettings& settings() const { return settings_; }
  const std::vector<Rect>& obstacles() const { return obstacles_; }
  const Vec2& world_size() const { return world_size_; }

  // The hinge's margin for obstacle i, m (in the metric of settings().obstacle_distance).
  double obstacle_margin(int i) const;
  // The base's distance to obstacle i in that metric, m (signed for kRectangle).
  double obstacle_distance(int i, const Vec2& p) const;

  // b(p): obstacle and wall hinges. The derivatives use settings().base_hessian unless `hessian`
  // is given explicitly.
  double base_penalty(const Vec2& p) const;
  BasePenalty base_penalty_derivatives(const Vec2& p) const;
  BasePenalty base_penalty_derivatives(const Vec2& p, HessianKind hessian) const;

  // l(x, u) = lambda_u ||u||^2 + b(p_R(x)).
  double running(const Vec8& x, const Vec4& u) const;
  // l_N(x) = w_T ||goal - FK_E(x)||^2 + b(p_R(x)) + (x - x*)^T W (x - x*).
  double terminal(const Vec8& x, const Vec2& goal) const;
  // Gradient and Hessian of l_N with respect to x: the FK term's and the hinges' Hessians per
  // settings() (terminal_hessian, base_hessian), or both of the given kind (kExact: the exact
  // Hessian of l_N).
  void terminal_derivatives(const Vec8& x, const Vec2& goal, Vec8& lx, Mat8& lxx) const;
  void terminal_derivatives(const Vec8& x, const Vec2& goal, HessianKind hessian, Vec8& lx, Mat8& lxx) const;

 private:
  void terminal_derivatives(const Vec8& x, const Vec2& goal, HessianKind hessian, HessianKind base_hessian, Vec8& lx,
                            Mat8& lxx) const;

  RobotParams robot_;
  RobotCostSettings settings_;
  std::vector<Rect> obstacles_;
  Vec2 world_size_;
  Mat8 w_sym_;        // W + W^T, the Hessian of the quadratic terminal state term
  bool has_state_term_;
};

}  // namespace bc
