// The four planners of the evaluation and their registry. Each is an estimator (or none), a goal
// rule and the shared GoalReacher:
//   naive   goal = the raw observation's position now (the paper's baseline); the last one while
//           the sensor gives none
//   ekf     goal = the EKF's estimate now (an ablation: filtering without forward prediction)
//   ekf-pf  goal = the particle predictor's mean at T from the EKF's belief (the paper's method)
//   oracle  goal = the true balloon at T from the engine's own rollout (the upper bound)
// A tick without an observation (PlannerInput::observed false): the EKF predicts and does not
// update, and ekf-pf's predictor predicts from that belief; the oracle does not look.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "planning/control/reach_guess.hpp"
#include "planning/estimation/catch_probability.hpp"
#include "planning/estimation/ekf.hpp"
#include "planning/estimation/goal_predictor.hpp"
#include "planning/planners/fault_injection.hpp"
#include "planning/planners/goal_reacher.hpp"
#include "planning/planners/registry.hpp"

namespace bc {
namespace {

int ticks_left(const PlannerContext& c, int tick) { return c.ticks - tick; }

// What the shipped planners share: the context, checked once; the GoalReacher; the command's
// guarantee (finite, within the limits); the faults a test may inject (FaultTarget).
template <class Robot>
class ArmPlanner : public Planner<Robot>, public FaultTarget {
 public:
  using typename Planner<Robot>::State;
  using typename Planner<Robot>::Control;
  explicit ArmPlanner(const PlannerSettings& s) : reacher_(s.reacher) {}

  void reset(const PlannerContext& context) override {
    check_context(context, Robot::kDrive);
    context_ = context;
    reacher_.reset(context);
    nan_goal_ = false;
    reset_estimator();
  }

  const PlanResult<Robot>& plan(const PlannerInput<Robot>& input) override {
    result_.belief.clear();
    // A tick outside 0..T-1 is planned as the nearest of them: the horizon T - t must stay within
    // 1..T, the solver's buffers (and T - t must not overflow).
    PlannerInput<Robot> in = input;
    in.tick = std::clamp(input.tick, 0, context_.ticks - 1);
    Control u = step(in, result_.belief);
    // The promise of Planner::plan: a command that is not finite (a state or goal gone bad in a way
    // no check caught) becomes braking from the state, or nothing if even that is not finite.
    if (!u.allFinite()) {
      result_.belief.fallback = true;
      u = Control::Zero();
      if (in.robot.allFinite()) {
        brake_plan(reacher_.robot(), in.robot, 1, brake_);
        if (brake_.front().allFinite()) u = brake_.front();
      }
    }
    result_.command = reacher_.robot().clamp(u);
    return result_;
  }

  void corrupt_covariance() override {}
  void corrupt_next_goal() override { nan_goal_ = true; }

 protected:
  virtual void reset_estimator() {}
  // The command of this tick, with the belief filled.
  virtual Control step(const PlannerInput<Robot>& in, Belief& belief) = 0;

  // The goal handed to the solver: NaN once after corrupt_next_goal.
  Vec2 solver_goal(const Vec2& goal) {
    if (!nan_goal_) return goal;
    nan_goal_ = false;
    return Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  }

  PlannerContext context_;
  GoalReacher<Robot> reacher_;

 private:
  PlanResult<Robot> result_;
  std::vector<Control> brake_;
  bool nan_goal_ = false;
};

template <class Robot>
class NaivePlanner final : public ArmPlanner<Robot> {
 public:
  using typename ArmPlanner<Robot>::Control;
  using ArmPlanner<Robot>::ArmPlanner;
  std::string name() const override { return "naive"; }

 protected:
  void reset_estimator() override { has_goal_ = false; }
  Control step(const PlannerInput<Robot>& in, Belief& belief) override {
    const Vec4& o = in.observation;
    if (!in.observed) {
      // Nothing seen: the goal stays the last observation's.
    } else if (o.head<2>().allFinite()) {
      goal_ = o.head<2>();
      has_goal_ = true;
    } else {
      belief.observation_rejected = true;
    }
    // Before any usable observation, hold the end effector where it is.
    if (!has_goal_) goal_ = this->reacher_.robot().end_effector(in.robot);
    return this->reacher_.act(in.tick, in.robot, this->solver_goal(goal_), belief);
  }

 private:
  Vec2 goal_ = Vec2::Zero();
  bool has_goal_ = false;
};

// The filter part of ekf and ekf-pf.
template <class Robot>
class FilteringPlanner : public ArmPlanner<Robot> {
 public:
  using typename ArmPlanner<Robot>::State;
  using typename ArmPlanner<Robot>::Control;
  explicit FilteringPlanner(const PlannerSettings& s) : ArmPlanner<Robot>(s), filter_settings_(s.filter) {}

  // A position correlation of 2 (|rho| <= 1 for any covariance), as rounding could leave it; the
  // filter's next step must repair it.
  void corrupt_covariance() override {
    if (!ekf_.initialized()) return;
    auto corrupt = [](auto& filter) {
      auto P = filter.P();
      P(0, 1) = P(1, 0) = 2.0 * std::sqrt(P(0, 0) * P(1, 1));
      filter.set_covariance_unchecked(P);
    };
    if (ekf_.settings().augment_phi) {
      corrupt(ekf_.filter5());
    } else {
      corrupt(ekf_.filter4());
    }
  }

 protected:
  void reset_estimator() override {
    const PlannerContext& c = this->context_;
    EkfSettings s = filter_settings_;
    s.turbulence = c.turbulence;
    s.observation_noise = c.observation_noise;
    s.phi_noise = c.phi_noise;
    s.measurement = c.measures;
    ekf_ = BalloonEkf(BalloonModel(c.wind, c.map, c.dt), s);
    ekf_.reset(c.phi_told);
    has_previous_ = false;
    reset_goal();
  }
  Control step(const PlannerInput<Robot>& in, Belief& belief) override {
    const Robot& robot = this->reacher_.robot();
    const int repairs_before = ekf_.stats().kalman.repairs;
    // The robot's bodies moved from last tick's state to this one's during the step just taken.
    const RobotBodies bodies = robot_bodies(robot, in.robot, has_previous_ ? previous_ : in.robot);
    previous_ = in.robot;
    has_previous_ = true;
    // No observation: the filter predicts without updating (a result of no update, not a rejection).
    UpdateResult r;
    if (in.observed) {
      r = ekf_.step(in.observation, robot.base(in.robot), bodies);
    } else {
      ekf_.step_unobserved(bodies);
    }
    belief.covariance_repairs = ekf_.stats().kalman.repairs - repairs_before;
    belief.nis = r.nis;
    belief.observation_rejected = !r.accepted();
    Vec2 goal = robot.end_effector(in.robot);
    const std::vector<Vec2>* avoid = nullptr;
    if (ekf_.initialized()) {
      belief.has_estimate = true;
      belief.estimate = ekf_.z();
      belief.cov = ekf_.Sigma();
      goal = choose_goal(in.tick, belief, avoid);
    }
    const Control u = this->reacher_.act(in.tick, in.robot, this->solver_goal(goal), belief, avoid);
    if (ekf_.initialized()) after_plan(in, belief);
    return u;
  }

  // Fills what the belief says of the plan just made (ekf-pf: p_catch).
  virtual void after_plan(const PlannerInput<Robot>&, Belief&) {}

  virtual void reset_goal() {}
  // The goal from the filter's belief (belief holds the estimate and covariance); `avoid` may be set
  // to the balloon's predicted path for the robot to keep clear of.
  virtual Vec2 choose_goal(int tick, Belief& belief, const std::vector<Vec2>*& avoid) = 0;

  EkfSettings filter_settings_;  // but for the scene's noises, set at reset
  BalloonEkf ekf_;
  State previous_ = State::Zero();  // the robot's state at the last tick, for its bodies' velocities
  bool has_previous_ = false;
};

template <class Robot>
class EkfPlanner final : public FilteringPlanner<Robot> {
 public:
  using FilteringPlanner<Robot>::FilteringPlanner;
  std::string name() const override { return "ekf"; }

 protected:
  Vec2 choose_goal(int, Belief& belief, const std::vector<Vec2>*&) override { return belief.estimate.head<2>(); }
};

template <class Robot>
class EkfPfPlanner final : public FilteringPlanner<Robot> {
 public:
  explicit EkfPfPlanner(const PlannerSettings& s)
      : FilteringPlanner<Robot>(s), predictor_settings_(s.predictor), catch_probability_(s.catch_probability) {}
  std::string name() const override { return "ekf-pf"; }

 protected:
  void reset_goal() override {
    const PlannerContext& c = this->context_;
    model_ = BalloonModel(c.wind, c.map, c.dt);
    predictor_ = std::make_unique<ParticleGoalPredictor>(model_, predictor_settings_, c.seed);
    path_.reserve(static_cast<std::size_t>(c.ticks) + 1);
  }
  Vec2 choose_goal(int tick, Belief& belief, const std::vector<Vec2>*& avoid) override {
    const BalloonEkf& ekf = this->ekf_;
    const int left = ticks_left(this->context_, tick);
    const GoalPrediction& g = predictor_->predict_joint(ekf.mean5(), ekf.cov5(), left);
    belief.goal_cov = g.cov;
    belief.particles.assign(g.points.begin(), g.points.end());
    // The path the robot keeps clear of: the estimate's mean rolled through the model.
    path_.clear();
    Vec4 z = ekf.z();
    path_.push_back(z.head<2>());
    for (int k = 0; k < left; ++k) {
      z = model_.step(z, ekf.phi());
      path_.push_back(z.head<2>());
    }
    avoid = &path_;
    return g.mean;
  }

  // p_catch: the particles at T against the planned end effector at T (catch_probability.hpp).
  void after_plan(const PlannerInput<Robot>& in, Belief& belief) override {
    const PlannerContext& c = this->context_;
    const Robot& robot = this->reacher_.robot();
    const auto& x_T = this->reacher_.planned_final_state();
    const Vec2 ee_T = robot.end_effector(x_T);
    const double extension = (ee_T - robot.base(x_T)).norm();
    const double seconds_left = ticks_left(c, in.tick) * c.dt;
    const ArmCostSettings& cost = this->reacher_.settings().cost;
    const double reach_bound = cost.w_reach > 0.0 ? cost.reach_max : 0.0;
    const double sigma_T = catch_probability_.terminal_sigma(c.observation_noise, extension, reach_bound, seconds_left);
    const double p = catch_probability_(belief.particles, ee_T, c.catch_radius, seconds_left, sigma_T);
    if (std::isfinite(p)) belief.p_catch = p;
  }

 private:
  ParticleSettings predictor_settings_;
  CatchProbability catch_probability_;
  std::unique_ptr<ParticleGoalPredictor> predictor_;
  BalloonModel model_;
  std::vector<Vec2> path_;
};

template <class Robot>
class OraclePlanner final : public ArmPlanner<Robot> {
 public:
  using typename ArmPlanner<Robot>::Control;
  using ArmPlanner<Robot>::ArmPlanner;
  std::string name() const override { return "oracle"; }
  bool needs_truth() const override { return true; }

 protected:
  void reset_estimator() override {
    if (!this->context_.rollout) throw PlannerContextError("oracle: the context has no rollout (PlannerContext::rollout)");
  }
  Control step(const PlannerInput<Robot>& in, Belief& belief) override {
    if (!in.truth) throw std::logic_error("oracle: the loop gave no true state (PlannerInput::truth)");
    const Vec4 z = this->context_.rollout(*in.truth, ticks_left(this->context_, in.tick), &path_);
    const Vec2 goal = z.head<2>();
    return this->reacher_.act(in.tick, in.robot, this->solver_goal(goal), belief, &path_);
  }

 private:
  std::vector<Vec2> path_;  // the true balloon's future, ticks t..T
};

template <class Robot, template <class> class P>
PlannerEntry<Robot> entry(const char* name, const char* description) {
  return {name, description, [](const PlannerSettings& s) -> std::unique_ptr<Planner<Robot>> {
            return std::make_unique<P<Robot>>(s);
          }};
}

}  // namespace

template <class Robot>
const PlannerRegistry<Robot>& builtin_planners() {
  static const PlannerRegistry<Robot> registry({
      entry<Robot, NaivePlanner>("naive", "plans to the raw observation's position now (the paper's baseline)"),
      entry<Robot, EkfPlanner>("ekf", "plans to the EKF's estimate now (filtering without prediction)"),
      entry<Robot, EkfPfPlanner>("ekf-pf",
                                 "plans to the particle predictor's mean at T from the EKF's belief (the paper's method)"),
      entry<Robot, OraclePlanner>("oracle", "plans to the true balloon at T from the engine's rollout (the upper bound)"),
  });
  return registry;
}

template const PlannerRegistry<HolonomicArm>& builtin_planners<HolonomicArm>();
template const PlannerRegistry<DifferentialArm>& builtin_planners<DifferentialArm>();

const std::vector<std::string>& planner_names() {
  static const std::vector<std::string> names = builtin_planners<HolonomicArm>().names();
  return names;
}

}  // namespace bc
