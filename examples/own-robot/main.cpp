// Your own robot on balloon-catch's planning libraries (docs/library.md, "Your own robot"): a flying
// catcher, a point mass with drag that the library knows nothing of. This file defines its dynamics
// and cost terms, checks their derivatives by finite differences, builds its planner from the
// library's pieces (the balloon EKF, the particle goal predictor, control-limited iLQR) and runs one
// episode of the paper's scene in a loop of its own, with a stand-in world where a real robot has
// sensors and motors.
//
//   own_robot [PLANNER] [SEED]   PLANNER: ekf-pf (default) or naive; SEED: 1 by default
//   own_robot --check            prints the derivative checks' errors
//
// It prints one line: the planner, the catcher's final distance to the balloon and whether that is a
// catch. Exit 2 for bad arguments, 3 if the derivatives disagree with their finite differences.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "planning/control/derivative_check.hpp"
#include "planning/control/ilqr.hpp"
#include "planning/estimation/ekf.hpp"
#include "planning/estimation/goal_predictor.hpp"
#include "planning/model/balloon_model.hpp"
#include "planning/model/rng.hpp"

namespace {

using bc::Vec2;
using bc::Vec4;

constexpr int kTicks = 80;  // T: the tick the catch is judged at, 8 s

// The dynamics (the Dynamics concept of planning/control/problem.hpp): state [x, y, vx, vy] (m, m/s),
// control [ax, ay] (m/s^2) within +-max_accel per axis, against a drag c v, so the top speed is
// max_accel / c. Semi-implicit Euler, as the library's robots: v' = v + dt (u - c v), p' = p + dt v'.
struct PointMass {
  static constexpr int kStates = 4, kControls = 2;
  using State = Eigen::Matrix<double, kStates, 1>;
  using Control = Eigen::Matrix<double, kControls, 1>;
  using StateMatrix = Eigen::Matrix<double, kStates, kStates>;
  using ControlMatrix = Eigen::Matrix<double, kControls, kControls>;
  using ControlJacobian = Eigen::Matrix<double, kStates, kControls>;

  double dt = 0.1;         // s per tick
  double drag = 0.5;       // c, 1/s
  double max_accel = 2.0;  // m/s^2 per axis

  State step(const State& x, const Control& u) const {
    State next;
    next.tail<2>() = x.tail<2>() + dt * (u - drag * x.tail<2>());
    next.head<2>() = x.head<2>() + dt * next.tail<2>();
    return next;
  }
  // A = df/dx, B = df/du: constant, as the drag is linear in v.
  void derivatives(const State&, const Control&, StateMatrix& A, ControlJacobian& B) const {
    const double k = 1.0 - drag * dt;  // dv'/dv
    A << 1, 0, dt * k, 0,
         0, 1, 0, dt * k,
         0, 0, k, 0,
         0, 0, 0, k;
    B << dt * dt, 0, 0, dt * dt, dt, 0, 0, dt;
  }
  Control limit() const { return Control::Constant(max_accel); }
};

using State = PointMass::State;
using Control = PointMass::Control;
using Term = bc::CostTerm<PointMass>;
using Expansion = bc::Expansion<PointMass>;

// The cost terms: each returns its value and adds its gradient and Hessian into the expansion q.
// weight ||u||^2 on every tick (running): the price of thrust, which keeps the plan from bursts.
struct Effort final : Term {
  double weight = 1.0e-3;  // 1 / (m/s^2)^2
  double value(int, const State&, const Control* u) const override { return weight * u->squaredNorm(); }
  void add_derivatives(int, const State&, const Control* u, Expansion& q) const override {
    q.Qu += 2.0 * weight * *u;
    q.Quu.diagonal().array() += 2.0 * weight;
  }
};

// weight ||p - goal||^2 at the final tick (terminal): the catch is judged there and only there.
struct ReachGoal final : Term {
  double weight = 100.0;  // 1/m^2
  Vec2 goal = Vec2::Zero();
  double value(int, const State& x, const Control*) const override {
    return weight * (x.head<2>() - goal).squaredNorm();
  }
  void add_derivatives(int, const State& x, const Control*, Expansion& q) const override {
    q.Qx.head<2>() += 2.0 * weight * (x.head<2>() - goal);
    q.Qxx.topLeftCorner<2, 2>().diagonal().array() += 2.0 * weight;
  }
};

// weight e_i^2 per axis on every node (a node term), e_i how far the catcher is outside
// [margin, size - margin]: a squared hinge, nothing inside, a growing push outside the walls.
struct InsideWalls final : Term {
  double weight = 5000.0, margin = 0.2;  // 1/m^2, m
  Vec2 world = Vec2(6.0, 6.0);           // m
  Vec2 excess(const State& x) const {
    const Vec2 low = Vec2::Constant(margin), high = world - low;
    return (x.head<2>() - low).cwiseMin(0.0) + (x.head<2>() - high).cwiseMax(0.0);
  }
  double value(int, const State& x, const Control*) const override { return weight * excess(x).squaredNorm(); }
  void add_derivatives(int, const State& x, const Control*, Expansion& q) const override {
    const Vec2 e = excess(x);
    q.Qx.head<2>() += 2.0 * weight * e;
    for (int i = 0; i < 2; ++i) q.Qxx(i, i) += e[i] != 0.0 ? 2.0 * weight : 0.0;
  }
};

// The derivatives the solver is given against central differences of step() and value(), where
// every term is active (past the left wall, moving, thrusting). Printed under --check or on failure.
bool derivatives_agree(const PointMass& robot, bool print) {
  const State x(-0.1, 2.0, 1.5, -0.7);
  const Control u(1.2, -0.4);
  const bc::DynamicsCheck d = bc::check_dynamics(robot, x, u);
  const std::pair<const char*, bc::CostTermCheck> terms[] = {
      {"effort", bc::check_cost_term(Effort{}, 0, x, &u)},
      {"reach goal", bc::check_cost_term(ReachGoal{}, kTicks, x, nullptr)},
      {"inside walls", bc::check_cost_term(InsideWalls{}, 0, x, nullptr)}};
  bool ok = d.ok();
  // A Gauss-Newton Hessian may differ from the differences (these are exact), but never be indefinite.
  for (const auto& [name, c] : terms) ok = ok && c.gradient_ok() && c.hessian_ok() && c.min_eigenvalue > -1e-9;
  if (!print && ok) return true;
  std::FILE* out = ok ? stdout : stderr;
  std::fprintf(out, "dynamics: A %.1e, B %.1e\n", d.A, d.B);
  for (const auto& [name, c] : terms) {
    std::fprintf(out, "%s: gradient %.1e, hessian %.1e, smallest eigenvalue %g\n", name,
                 std::max(c.gradient_x, c.gradient_u), std::max({c.hessian_xx, c.hessian_uu, c.hessian_ux}),
                 c.min_eigenvalue);
  }
  std::fprintf(out, "%s\n", ok ? "derivatives agree" : "derivatives disagree with their finite differences");
  return ok;
}

// The catcher's planner from the library's pieces. Each tick the goal is the particle predictor's
// mean of the balloon at T from the EKF's belief (ekf-pf), or the raw observation's position now
// (naive); iLQR plans the ticks left to T (a shrinking horizon), warm-started from the last plan.
// Built once per episode: a tick allocates nothing.
class CatcherPlanner {
 public:
  CatcherPlanner(const PointMass& robot, const bc::BalloonModel& balloon, double phi_told, bool predict,
                 std::uint64_t seed)
      : predict_(predict), ekf_(balloon, filter_settings()), predictor_(balloon, bc::ParticleSettings{300}, seed),
        problem_{robot, {}, -robot.limit(), robot.limit()}, solver_(problem_, bc::IlqrSettings{}, kTicks) {
    problem_.cost.running = {&effort_};
    problem_.cost.terminal = {&goal_};
    problem_.cost.nodes = {&walls_};
    ekf_.reset(phi_told);
    plan_.reserve(kTicks);
  }
  CatcherPlanner(const CatcherPlanner&) = delete;  // the problem points at the terms, the solver at it
  CatcherPlanner& operator=(const CatcherPlanner&) = delete;

  Control plan(int tick, const Vec4& observation, const State& x) {
    const int left = kTicks - tick;
    if (tick == 0) goal_.goal = x.head<2>();  // until the balloon is seen: stay
    if (predict_) {
      ekf_.step(observation, x.head<2>());  // its noise model: sigma = 0.2 |catcher - balloon|
      if (ekf_.initialized()) goal_.goal = predictor_.predict_joint(ekf_.mean5(), ekf_.cov5(), left).mean;
    } else if (observation.head<2>().allFinite()) {
      goal_.goal = observation.head<2>();
    }
    // The last plan without the control already applied is this solve's first guess.
    if (!plan_.empty()) bc::shift_plan(plan_, left);
    if (!solver_.solve(x, left, plan_).failed) {
      plan_.assign(solver_.controls().begin(), solver_.controls().end());
    } else if (plan_.empty()) {
      plan_.assign(static_cast<std::size_t>(left), Control::Zero());  // no plan yet: coast, the drag brakes
    }  // else keep the last plan, shifted
    return plan_.front();  // within the limits, as all the solver's controls are
  }

 private:
  static bc::EkfSettings filter_settings() {
    bc::EkfSettings s;
    s.observation_noise = 0.2;  // the sensor's sigma per m of distance
    return s;
  }

  bool predict_;
  bc::BalloonEkf ekf_;
  bc::ParticleGoalPredictor predictor_;
  Effort effort_;
  ReachGoal goal_;
  InsideWalls walls_;
  bc::Problem<PointMass> problem_;  // after the terms it points at
  bc::Ilqr<PointMass> solver_;      // after the problem it references
  std::vector<Control> plan_;
};

std::uint64_t parse_seed(const std::string& s) {
  if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos) {
    throw std::invalid_argument("seed '" + s + "' is not a whole number in [0, 10^19)");
  }
  return std::stoull(s);
}

}  // namespace

int main(int argc, char** argv) try {
  const std::string name = argc > 1 ? argv[1] : "ekf-pf";
  const PointMass robot;
  if (name == "--check") return derivatives_agree(robot, true) ? 0 : 3;
  if (name != "ekf-pf" && name != "naive") {
    std::fprintf(stderr, "own_robot: unknown planner '%s' (expected ekf-pf or naive)\n", name.c_str());
    return 2;
  }
  const std::uint64_t seed = argc > 2 ? parse_seed(argv[2]) : 1;
  if (!derivatives_agree(robot, false)) return 3;

  // The paper's scene: what the catcher knows of the balloon's world (its model g and the map M).
  const double catch_radius = 0.3, phi_true = -1.0;
  bc::WindField wind;
  bc::BalloonMap map;
  wind.center = Vec2(3.0, 3.0);
  map.world_size = Vec2(6.0, 6.0);
  // The obstacles, given once: the balloon bounces off them and the wind disperses from their centres.
  for (const Vec2& c : {Vec2(2, 2), Vec2(4, 2), Vec2(2, 4), Vec2(4, 4)}) {
    map.obstacles.push_back(bc::Rect{c, Vec2(0.4, 0.4)});
  }
  const bc::BalloonModel world(wind, map, robot.dt);

  // The stand-in world's randomness, a stream per purpose: the phi the catcher is told (20 % noise),
  // the balloon's start (clear of the walls, the obstacles and the catcher), the sensor's noise. The
  // catcher flies over the obstacles: nothing in this world stops it.
  bc::Rng told(seed, bc::Stream::kPhiTold), start(seed, bc::Stream::kStart), sensor(seed, bc::Stream::kObservation);
  const double phi_told = told.normal(phi_true, 0.2 * std::abs(phi_true));
  State x(0.5, 0.5, 0.0, 0.0);  // the catcher, at rest in a corner
  Vec4 balloon = Vec4::Zero();
  for (bool clear = false; !clear;) {
    balloon.y() = start.uniform(0.5, 5.5);
    balloon.x() = start.uniform(0.5, 5.5);
    clear = (balloon.head<2>() - x.head<2>()).norm() >= 1.0;
    for (const bc::Rect& o : map.obstacles) clear = clear && (balloon.head<2>() - o.center).norm() >= 0.6;
  }
  balloon[2] = start.normal(0.0, 0.2);
  balloon[3] = start.normal(0.0, 0.2);

  CatcherPlanner planner(robot, world, phi_told, name == "ekf-pf", seed);
  for (int t = 0; t < kTicks; ++t) {
    // Sense: the balloon's state plus noise growing with its distance from the catcher.
    const double sigma = 0.2 * (x.head<2>() - balloon.head<2>()).norm();
    Vec4 o;
    for (int i = 0; i < 4; ++i) o[i] = balloon[i] + sigma * sensor.normal();
    // Plan and act (a real catcher sends u to its motors); the world moves on.
    x = robot.step(x, planner.plan(t, o, x));
    balloon = world.step(balloon, phi_true);
  }
  const double distance = (x.head<2>() - balloon.head<2>()).norm();
  std::printf("%s: final distance %.3f m, %s\n", name.c_str(), distance,
              distance <= catch_radius ? "caught" : "missed");
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "own_robot: %s\n", e.what());
  return 2;
}
