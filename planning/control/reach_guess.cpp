#include "planning/control/reach_guess.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace bc {

namespace {

// Minimum-energy controls of the scalar double integrator v(t+1) = v + dt u, q(t+1) = q + dt v(t+1)
// from (q0, v0) over n ticks subject to up to three linear equalities, each q(k) = value or
// v(k) = value: u = C^T (C C^T)^{-1} (d - free response). Adds u(t) * dir to out[first + t], dir
// being the axis in command space (a joint, or a direction of the base).
struct Equality {
  int tick;       // k, 1..n
  bool velocity;  // v(k) instead of q(k)
  double value;
};

void add_min_energy(int n, double dt, double q0, double v0, const Equality* eq, int m, const Vec4& dir,
                    std::vector<Vec4>& out, int first = 0) {
  // Row i of C at tick t: q(k) depends on u(t), t < k, by dt^2 (k - t); v(k) by dt.
  const auto coeff = [&](const Equality& e, int t) {
    if (t >= e.tick) return 0.0;
    return e.velocity ? dt : dt * dt * static_cast<double>(e.tick - t);
  };
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  for (int i = 0; i < m; ++i) {
    const double k = static_cast<double>(eq[i].tick);
    d[i] = eq[i].value - (eq[i].velocity ? v0 : q0 + k * dt * v0);
    for (int j = 0; j < m; ++j) {
      double g = 0.0;
      for (int t = 0; t < n; ++t) g += coeff(eq[i], t) * coeff(eq[j], t);
      G(i, j) = g;
    }
  }
  // Unused rows get an identity so the solve stays 3x3; a tiny ridge covers the short horizons
  // where the equalities are dependent (n = 1: one control for a position and a velocity).
  for (int i = m; i < 3; ++i) G(i, i) = 1.0;
  G.diagonal().array() += 1.0e-12 * (1.0 + G.trace());
  const Eigen::Vector3d y = G.ldlt().solve(d);
  for (int t = 0; t < n; ++t) {
    double u = 0.0;
    for (int i = 0; i < m; ++i) u += coeff(eq[i], t) * y[i];
    out[static_cast<std::size_t>(first + t)] += u * dir;
  }
}

}  // namespace

void reach_guess(const RobotParams& robot, const Vec8& x0, const Vec2& goal, int horizon, double dt, double offset,
                 std::vector<Vec4>& out) {
  const int n = std::max(horizon, 0);
  out.resize(static_cast<std::size_t>(n));
  for (Vec4& u : out) u.setZero();
  if (n == 0) return;
  const Equality stop{n, true, 0.0};
  // Joints: to rest, each in its own axis.
  for (int j = 0; j < 2; ++j) {
    Vec4 dir = Vec4::Zero();
    dir[2 + j] = 1.0;
    add_min_energy(n, dt, 0.0, x0[rx::kDTheta1 + j], &stop, 1, dir, out);
  }
  // Where the joints come to rest, and hence where the base must go.
  Vec8 x = x0;
  for (int t = 0; t < n; ++t) x = robot_step(x, out[static_cast<std::size_t>(t)], dt);
  const Vec2 target = goal - (end_effector(robot, x) - x.head<2>());
  // Base: along the straight line to the target and sideways to it, two independent axes.
  const Vec2 along = target - x0.head<2>();
  const double length = along.norm();
  const Vec2 e_along = length > 1.0e-9 ? Vec2(along / length) : Vec2(1.0, 0.0);
  const Vec2 e_left(-e_along.y(), e_along.x());
  const Vec2 v0 = x0.segment<2>(rx::kBaseVx);
  Vec4 dir = Vec4::Zero();
  dir.head<2>() = e_along;
  const Equality to_target[2] = {{n, false, length}, stop};
  add_min_energy(n, dt, 0.0, v0.dot(e_along), to_target, 2, dir, out);
  dir.head<2>() = e_left;
  if (offset != 0.0 && n >= 4) {
    const Equality detour[3] = {{n / 2, false, offset}, {n, false, 0.0}, stop};
    add_min_energy(n, dt, 0.0, v0.dot(e_left), detour, 3, dir, out);
  } else {
    const Equality back[2] = {{n, false, 0.0}, stop};
    add_min_energy(n, dt, 0.0, v0.dot(e_left), back, 2, dir, out);
  }
  const Vec4 limit = robot_control_limit(robot);
  for (Vec4& u : out) u = u.cwiseMax(-limit).cwiseMin(limit);
}

void reach_guess(const HolonomicArm& robot, const Vec8& x0, const Vec2& goal, int horizon, double offset,
                 std::vector<Vec4>& out) {
  reach_guess(robot.params(), x0, goal, horizon, robot.dt(), offset, out);
}

int multistart_candidates(const MultiStartSettings& m) {
  return std::clamp(m.detours, 0, 8) + (m.straight ? 1 : 0);
}

double multistart_offset(const MultiStartSettings& m, int candidate) {
  // Candidate 0 is the straight guess when there is one; then +d, -d, +2d, -2d, ...
  const int i = m.straight ? candidate : candidate + 1;
  if (i == 0) return 0.0;
  const double side = (i % 2 == 1) ? 1.0 : -1.0;
  const int multiple = (i + 1) / 2;  // 1, 1, 2, 2, ...
  return side * m.detour_offset * static_cast<double>(multiple);
}

void reach_guess(const DifferentialArm& robot, const DifferentialArm::State& x0, const Vec2& goal, int horizon,
                 double offset, std::vector<Vec4>& out, double extension) {
  const int n = std::max(horizon, 0);
  out.resize(static_cast<std::size_t>(n));
  for (Vec4& u : out) u.setZero();
  if (n == 0) return;
  const double dt = robot.dt();
  const Equality stop{n, true, 0.0};
  const RobotParams& p = robot.params();
  constexpr double kPi = 3.14159265358979323846;
  // Joints: each in its own axis (controls 2 and 3), to rest where they are, or at the configuration
  // that holds the end effector `extension` ahead of the base: the elbow on the side it is on now,
  // the shoulder the nearest turn to where it is.
  const bool unfold = extension > 0.0;
  double joint_target[2] = {0.0, 0.0};  // displacements from x0, when unfolding
  if (unfold) {
    const double l1 = p.links[0], l2 = p.links[1];
    const double c2 = std::clamp((extension * extension - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0);
    const double theta2 = std::copysign(std::acos(c2), x0[dx::kTheta2]);
    double theta1 = -std::atan2(l2 * std::sin(theta2), l1 + l2 * std::cos(theta2));
    theta1 += 2.0 * kPi * std::round((x0[dx::kTheta1] - theta1) / (2.0 * kPi));
    joint_target[0] = theta1 - x0[dx::kTheta1];
    joint_target[1] = theta2 - x0[dx::kTheta2];
  }
  for (int j = 0; j < 2; ++j) {
    Vec4 dir = Vec4::Zero();
    dir[2 + j] = 1.0;
    const Equality to_target[2] = {{n, false, joint_target[j]}, stop};
    add_min_energy(n, dt, 0.0, x0[dx::kDTheta1 + j], unfold ? to_target : &stop, unfold ? 2 : 1, dir, out);
  }
  DifferentialArm::State x = x0;
  for (int t = 0; t < n; ++t) x = robot.step(x, out[static_cast<std::size_t>(t)]);
  // The arm as it will be, in the base's frame, FK_E - p_R = R(psi) local: the planar arm's forward
  // kinematics (robot_model's) with the base at the origin, heading along x.
  Vec8 arm = Vec8::Zero();
  arm[rx::kTheta1] = x[dx::kTheta1];
  arm[rx::kTheta2] = x[dx::kTheta2];
  const Vec2 local = end_effector(p, arm);
  const Vec2 p0 = x0.head<2>();
  // The heading psi from which driving straight ends on target = goal - R(psi) local, psi pointing at
  // the target: a fixed point, found from the goal's direction in a few steps (it contracts while the
  // target is farther than the arm's reach; nearer, the turn alone places the end effector).
  const auto rotate = [](double a, const Vec2& v) {
    return Vec2(std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y());
  };
  const Vec2 to_goal = goal - p0;
  double psi = std::atan2(to_goal.y(), to_goal.x());
  Vec2 target = goal - rotate(psi, local);
  if (to_goal.norm() > local.norm()) {
    for (int k = 0; k < 4; ++k) {
      const Vec2 d = target - p0;
      psi = std::atan2(d.y(), d.x());
      target = goal - rotate(psi, local);
    }
  } else {
    psi = std::atan2(to_goal.y(), to_goal.x()) - std::atan2(local.y(), local.x());
    target = goal - rotate(psi, local);
  }
  // The turn, the short way unless offset asks for a side, to rest at tick k: the shortest minimum-
  // energy turn whose peak acceleration (6 turn / tau^2 from rest to rest) is half the turning limit,
  // tau = sqrt(12 |turn| / max_turn_accel), 1.8 s for a quarter turn, and at most half the horizon.
  // Not over half the horizon always: the guess is made again at every multi-start, so a base that
  // always turns over half of what is left sets off ever later.
  double turn = std::remainder(psi - x0[dx::kHeading], 2.0 * kPi);
  if (offset > 0.0 && turn < 0.0) turn += 2.0 * kPi;
  if (offset < 0.0 && turn > 0.0) turn -= 2.0 * kPi;
  const int half = std::max(n / 2, 1);
  // As a double first: a turning limit of 0 gives an infinite tau, a NaN turn a NaN one (then: half).
  const double ticks = std::ceil(std::sqrt(12.0 * std::abs(turn) / p.max_turn_accel) / dt);
  const int k = ticks < half ? std::max(static_cast<int>(ticks), 1) : half;
  const Equality turned[2] = {{k, false, turn}, {k, true, 0.0}};
  add_min_energy(n, dt, 0.0, x0[dx::kTurnRate], turned, 2, Vec4(0.0, 1.0, 0.0, 0.0), out);
  // Forward: the speed brought to rest while the base turns, then, from where the base then stands,
  // the distance along the new heading, to rest. Not one solve over the whole horizon with no net
  // travel by tick k: its minimum-energy answer backs the base up before k to gain speed after it, and
  // from the start corner that drives it into the wall behind it, a guess so costly that the
  // multi-start chose a full turn the other way instead (docs/results.md).
  const Vec4 forward(1.0, 0.0, 0.0, 0.0);
  const Equality rest{k, true, 0.0};
  add_min_energy(k, dt, 0.0, x0[dx::kSpeed], &rest, 1, forward, out);
  if (n > k) {
    DifferentialArm::State y = x0;
    for (int t = 0; t < k; ++t) y = robot.step(y, robot.clamp(out[static_cast<std::size_t>(t)]));
    const double distance = (target - y.head<2>()).dot(Vec2(std::cos(psi), std::sin(psi)));
    const Equality drive[2] = {{n - k, false, distance}, {n - k, true, 0.0}};
    add_min_energy(n - k, dt, 0.0, y[dx::kSpeed], drive, 2, forward, out, k);
  }
  for (Vec4& u : out) u = robot.clamp(u);
}

}  // namespace bc
