#pragma once
// The planners' cost for a base carrying the paper's 2-link arm (docs/method.md), as terms of the
// generic solver (problem.hpp), for any robot model with the arm_robot.hpp kinematics (HolonomicArm,
// DifferentialArm):
//   J = sum_{t<N} [ lambda_u ||u_t||^2 + b(p_R(x_t)) + m_t(x_t) ]
//       + w_T ||goal - FK_E(x_N)||^2 + b(p_R(x_N)) + w_reach max(0, r(theta2_N) - reach_max)^2 + m_N(x_N)
// where b is a repulsive penalty on the base position p_R: a squared hinge per obstacle,
// w_obs max(0, margin - dist(p_R, obstacle))^2, plus a squared hinge keeping the base inside the walls.
// The paper's running loss sum_obs ||p_R - p_obs||^2 would, minimised, pull the base towards the
// obstacles (its minimum is their mean); the hinge only pushes, and only near an obstacle.
// r(theta2) = |FK_E - p_R| is the arm's extension: the reach term ends the plan with the base near
// the end effector (the planners' reason: the observation noise grows with the base's distance).
// m_t keeps the base and the links clear of a disc moving along a known path (the balloon's
// predicted one), on every node.
#include <vector>

#include "planning/control/problem.hpp"
#include "planning/model/arm_robot.hpp"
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

struct ArmCostSettings {
  double lambda_u = 1.0e-3;          // weight of ||u||^2 per tick, 1 / (m/s^2)^2 (rad/s^2 for joints)
  double w_terminal = 100.0;         // w_T, weight of ||goal - FK_E(x_N)||^2, 1/m^2
  double w_obstacle = 5000.0;        // w_obs, weight of the squared obstacle hinge per tick, 1/m^2
  double obstacle_clearance = 0.05;  // m, added to the contact distance to form the hinge's margin
  ObstacleDistance obstacle_distance = ObstacleDistance::kRectangle;
  double w_wall = 5000.0;            // weight of the squared wall hinge per tick, 1/m^2; 0 disables
  double wall_clearance = 0.05;      // m: the base centre is kept in [r + c, size - r - c] per axis
  HessianKind terminal_hessian = HessianKind::kGaussNewton;  // of the FK terminal term
  HessianKind base_hessian = HessianKind::kGaussNewton;      // of the obstacle and wall hinges
  // Optional terminal hinge on the arm's extension r = |FK_E(x_N) - p_R(x_N)|, a function of theta2
  // alone: w_reach max(0, r - reach_max)^2. Zero by default; the planners set it (GoalReacher).
  double w_reach = 0.0;              // 1/m^2
  double reach_max = 0.6;            // m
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
// from c. Gradient and Gauss-Newton Hessian in the configuration q; the closest point of each
// segment is held fixed in the derivative (exact where it is interior: the distance is stationary
// there).
template <int NQ>
struct ArmPenalty {
  double value = 0.0;
  Eigen::Matrix<double, NQ, 1> grad = Eigen::Matrix<double, NQ, 1>::Zero();
  Eigen::Matrix<double, NQ, NQ> hess = Eigen::Matrix<double, NQ, NQ>::Zero();
};
template <class Robot>
ArmPenalty<Robot::kConfig> arm_disc_penalty(const Robot& robot, const typename Robot::State& x, const Vec2& c,
                                            double margin, double weight);

// The obstacle and wall hinges b(p) on the base position: the map and the weights, pure and const.
class BaseHinges {
 public:
  // Copies the obstacles once; world_size is the world rectangle [0, w] x [0, h], m.
  BaseHinges(double base_radius, const ArmCostSettings& settings, const std::vector<Rect>& obstacles,
             const Vec2& world_size);

  const std::vector<Rect>& obstacles() const { return obstacles_; }
  const Vec2& world_size() const { return world_size_; }
  // The hinge's margin for obstacle i, m (in the metric of settings().obstacle_distance).
  double obstacle_margin(int i) const;
  // The base's distance to obstacle i in that metric, m (signed for kRectangle).
  double obstacle_distance(int i, const Vec2& p) const;

  double value(const Vec2& p) const;
  // value() is never negative: each hinge is added only with a positive weight.
  bool nonnegative() const { return true; }
  // With the Hessian per settings().base_hessian, or of the kind given.
  BasePenalty derivatives(const Vec2& p) const;
  BasePenalty derivatives(const Vec2& p, HessianKind hessian) const;

 private:
  // What value() and derivatives() test every node against, computed once: per obstacle its centre,
  // the half size the per-axis rejection subtracts (zero for kCenter) and its margin; the walls'
  // bounds on the base centre.
  struct ObstacleBounds {
    Vec2 center, half;
    double margin;
  };
  double base_radius_;
  ArmCostSettings settings_;
  std::vector<Rect> obstacles_;
  Vec2 world_size_;
  std::vector<ObstacleBounds> bounds_;
  double wall_lo_ = 0.0;
  Vec2 wall_hi_ = Vec2::Zero();
};

// ---------------------------------------------------------------------------------------------
// The terms. Each is a CostTerm of the robot model; ArmCost below assembles them.

// lambda_u ||u||^2 (running).
template <class Dynamics>
class ControlEffort final : public CostTerm<Dynamics> {
 public:
  using typename CostTerm<Dynamics>::State;
  using typename CostTerm<Dynamics>::Control;
  explicit ControlEffort(double lambda_u) : lambda_u_(lambda_u) {}
  double value(int, const State&, const Control* u) const override { return lambda_u_ * u->squaredNorm(); }
  bool nonnegative() const override { return lambda_u_ >= 0.0; }
  void add_derivatives(int, const State&, const Control* u, Expansion<Dynamics>& q) const override {
    const double two_lambda = 2.0 * lambda_u_;
    q.Qu += two_lambda * *u;
    q.Quu.diagonal().array() += two_lambda;
  }

 private:
  double lambda_u_;
};

// b(p_R(x)) (running and terminal). The base is x.head<2>() in every arm robot.
template <class Dynamics>
class BaseHingeTerm final : public CostTerm<Dynamics> {
 public:
  using typename CostTerm<Dynamics>::State;
  using typename CostTerm<Dynamics>::Control;
  explicit BaseHingeTerm(const BaseHinges& hinges) : hinges_(hinges) {}
  double value(int, const State& x, const Control*) const override { return hinges_.value(x.template head<2>()); }
  bool nonnegative() const override { return hinges_.nonnegative(); }
  void add_derivatives(int, const State& x, const Control*, Expansion<Dynamics>& q) const override {
    const BasePenalty b = hinges_.derivatives(x.template head<2>());
    q.Qx.template head<2>() += b.grad;
    q.Qxx.template topLeftCorner<2, 2>() += b.hess;
  }

 private:
  const BaseHinges& hinges_;
};

// w_T ||goal - FK_E(x)||^2 (terminal), with the goal set before each solve.
template <class Robot>
class EndEffectorGoal final : public CostTerm<Robot> {
 public:
  using typename CostTerm<Robot>::State;
  using typename CostTerm<Robot>::Control;
  EndEffectorGoal(const Robot& robot, double weight, HessianKind hessian)
      : robot_(robot), weight_(weight), hessian_(hessian) {}
  void set_goal(const Vec2& goal) { goal_ = goal; }
  const Vec2& goal() const { return goal_; }
  void set_hessian(HessianKind hessian) { hessian_ = hessian; }
  double value(int, const State& x, const Control*) const override {
    return weight_ * (robot_.end_effector(x) - goal_).squaredNorm();
  }
  bool nonnegative() const override { return weight_ >= 0.0; }
  void add_derivatives(int, const State& x, const Control*, Expansion<Robot>& q) const override;

 private:
  const Robot& robot_;
  double weight_;
  HessianKind hessian_;
  Vec2 goal_ = Vec2::Zero();
};

// w_reach max(0, r(theta2) - reach_max)^2 (terminal); nothing when w_reach is 0.
template <class Robot>
class ArmReach final : public CostTerm<Robot> {
 public:
  using typename CostTerm<Robot>::State;
  using typename CostTerm<Robot>::Control;
  ArmReach(const Robot& robot, double weight, double reach_max) : robot_(robot), weight_(weight), reach_max_(reach_max) {}
  double value(int, const State& x, const Control*) const override;
  void add_derivatives(int, const State& x, const Control*, Expansion<Robot>& q) const override;
  bool nonnegative() const override { return true; }  // 0 for a weight <= 0

 private:
  const Robot& robot_;
  double weight_, reach_max_;
};

// (x - x*)^T W (x - x*) (terminal): a terminal state cost of any dynamics; W is used symmetrised.
template <class Dynamics>
class StateQuadratic final : public CostTerm<Dynamics> {
 public:
  using typename CostTerm<Dynamics>::State;
  using typename CostTerm<Dynamics>::Control;
  using Matrix = typename Dynamics::StateMatrix;
  StateQuadratic(const Matrix& W, const State& target) : W_(W), W_sym_(W + W.transpose()), target_(target) {}
  double value(int, const State& x, const Control*) const override {
    const State e = x - target_;
    return e.dot(W_ * e);
  }
  void add_derivatives(int, const State& x, const Control*, Expansion<Dynamics>& q) const override {
    q.Qx += W_sym_ * (x - target_);
    q.Qxx += W_sym_;
  }

 private:
  Matrix W_, W_sym_;
  State target_;
};

// The base and the links kept clear of a disc moving along a path (node term): path[t] is its centre
// at node t of the next solves (t = 0 is x0's tick; nodes past the path's end are free), penalised by
// disc_penalty(p_R(t), path[t], margin, weight) plus, with arm_margin > 0, arm_disc_penalty (same
// weight). The base running into the balloon knocks it off the path the goal was predicted on.
template <class Robot>
class MovingDisc final : public CostTerm<Robot> {
 public:
  using typename CostTerm<Robot>::State;
  using typename CostTerm<Robot>::Control;
  // max_nodes: the longest path kept (max_horizon + 1); reserved here, so set() allocates nothing.
  MovingDisc(const Robot& robot, int max_nodes);
  void set(const std::vector<Vec2>& path, double margin, double weight, double arm_margin);
  void clear() { path_.clear(); }
  double value(int t, const State& x, const Control*) const override;
  void add_derivatives(int t, const State& x, const Control*, Expansion<Robot>& q) const override;
  bool nonnegative() const override { return path_.empty() || weight_ >= 0.0; }

 private:
  const Robot& robot_;
  std::size_t max_nodes_;
  std::vector<Vec2> path_;
  double margin_ = 0.0, weight_ = 0.0, arm_margin_ = 0.0;
};

// The whole cost of a planner, its terms in the order above: running [effort, base hinges], terminal
// [goal, base hinges, reach], nodes [moving disc]. It owns the terms and its cost() points at them:
// neither copied nor moved.
template <class Robot>
class ArmCost {
 public:
  ArmCost(const Robot& robot, const ArmCostSettings& settings, const std::vector<Rect>& obstacles,
          const Vec2& world_size, int max_horizon);
  ArmCost(const ArmCost&) = delete;
  ArmCost& operator=(const ArmCost&) = delete;

  const Cost<Robot>& cost() const { return cost_; }
  const ArmCostSettings& settings() const { return settings_; }
  const BaseHinges& hinges() const { return hinges_; }
  EndEffectorGoal<Robot>& goal() { return goal_; }
  MovingDisc<Robot>& moving_disc() { return disc_; }

 private:
  ArmCostSettings settings_;
  BaseHinges hinges_;
  ControlEffort<Robot> effort_;
  BaseHingeTerm<Robot> base_;
  EndEffectorGoal<Robot> goal_;
  ArmReach<Robot> reach_;
  MovingDisc<Robot> disc_;
  Cost<Robot> cost_;
};

}  // namespace bc

#include "planning/control/arm_cost_impl.hpp"
