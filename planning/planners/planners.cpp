// The four planners of the evaluation and their registry. Each is an estimator (or none), a goal
// rule and the shared GoalReacher:
//   naive   goal = the raw observation's position now (the paper's baseline)
//   ekf     goal = the EKF's estimate now (an ablation: filtering without forward prediction)
//   ekf-pf  goal = the particle predictor's mean at T from the EKF's belief (the paper's method)
//   oracle  goal = the true balloon at T from the engine's own rollout (the upper bound)
#include <cmath>
#include <limits>
#include <stdexcept>

#include "planning/estimation/ekf.hpp"
#include "planning/estimation/goal_predictor.hpp"
#include "planning/planners/goal_reacher.hpp"
#include "planning/planners/planner.hpp"
#include "planning/planners/planner_settings.hpp"

namespace bc {
namespace {

int ticks_left(const PlannerContext& c, int tick) { return c.ticks - tick; }

// PlannerFaults::nan_goal: what a diverged predictor would hand the solver.
Vec2 faulty_goal(const PlannerInput& in, const Vec2& goal) {
  return in.faults.nan_goal ? Vec2::Constant(std::numeric_limits<double>::quiet_NaN()) : goal;
}

class NaivePlanner final : public Planner {
 public:
  explicit NaivePlanner(const PlannerSettings& s) : reacher_(s.reacher) {}
  std::string name() const override { return "naive"; }
  void reset(const PlannerContext& context) override {
    context_ = context;
    reacher_.reset(context);
    has_goal_ = false;
  }
  Vec4 plan(const PlannerInput& in, PlanDebug& debug) override {
    if (in.observation.head<2>().allFinite()) {
      goal_ = in.observation.head<2>();
      has_goal_ = true;
    } else {
      debug.observation_rejected = true;
    }
    // Before any usable observation, hold the end effector where it is.
    if (!has_goal_) goal_ = end_effector(context_.robot, in.robot);
    return reacher_.act(in.tick, in.robot, faulty_goal(in, goal_), debug);
  }

 private:
  PlannerContext context_;
  GoalReacher reacher_;
  Vec2 goal_ = Vec2::Zero();
  bool has_goal_ = false;
};

// The filter part of ekf and ekf-pf.
class FilteringPlanner : public Planner {
 public:
  explicit FilteringPlanner(const PlannerSettings& s) : filter_settings_(s.filter), reacher_(s.reacher) {}
  void reset(const PlannerContext& context) override {
    context_ = context;
    EkfSettings s = filter_settings_;
    s.turbulence = context.turbulence;
    s.observation_noise = context.observation_noise;
    s.phi_noise = context.phi_noise;
    ekf_ = BalloonEkf(BalloonModel(context.wind, context.map, context.dt), s);
    ekf_.reset(context.phi_told);
    has_previous_ = false;
    reacher_.reset(context);
    reset_goal();
  }
  Vec4 plan(const PlannerInput& in, PlanDebug& debug) override {
    if (in.faults.indefinite_covariance) make_covariance_indefinite();
    const int repairs_before = ekf_.stats().kalman.repairs;
    // The robot's bodies moved from last tick's state to this one's during the step just taken.
    const RobotBodies bodies = robot_bodies(context_.robot, in.robot, has_previous_ ? previous_ : in.robot, context_.dt);
    previous_ = in.robot;
    has_previous_ = true;
    const UpdateResult r = ekf_.step(in.observation, in.robot.head<2>(), bodies);
    debug.covariance_repairs = ekf_.stats().kalman.repairs - repairs_before;
    debug.nis = r.nis;
    debug.observation_rejected = !r.accepted();
    Vec2 goal = end_effector(context_.robot, in.robot);
    if (ekf_.initialized()) {
      debug.has_estimate = true;
      debug.estimate = ekf_.z();
      debug.cov = ekf_.Sigma();
      goal = choose_goal(in.tick, debug);
    }
    const std::vector<Vec2>* avoid = avoid_path_;
    avoid_path_ = nullptr;
    return reacher_.act(in.tick, in.robot, faulty_goal(in, goal), debug, avoid);
  }

  // PlannerFaults::indefinite_covariance: a position correlation of 2 (|rho| <= 1 for any
  // covariance), as rounding could leave it; the filter's next step must repair it.
  void make_covariance_indefinite() {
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
  virtual void reset_goal() {}
  // The goal from the filter's belief (debug holds the estimate and covariance).
  virtual Vec2 choose_goal(int tick, PlanDebug& debug) = 0;

  PlannerContext context_;
  EkfSettings filter_settings_;  // but for the scene's noises, set at reset
  BalloonEkf ekf_;
  GoalReacher reacher_;
  const std::vector<Vec2>* avoid_path_ = nullptr;  // set by choose_goal for this tick, if it predicts one
  Vec8 previous_ = Vec8::Zero();  // the robot's state at the last tick, for its bodies' velocities
  bool has_previous_ = false;
};

class EkfPlanner final : public FilteringPlanner {
 public:
  explicit EkfPlanner(const PlannerSettings& s) : FilteringPlanner(s) {}
  std::string name() const override { return "ekf"; }

 protected:
  Vec2 choose_goal(int, PlanDebug& debug) override { return debug.estimate.head<2>(); }
};

class EkfPfPlanner final : public FilteringPlanner {
 public:
  explicit EkfPfPlanner(const PlannerSettings& s) : FilteringPlanner(s), particles_(s.particles) {}
  std::string name() const override { return "ekf-pf"; }

 protected:
  void reset_goal() override {
    model_ = BalloonModel(context_.wind, context_.map, context_.dt);
    predictor_ = std::make_unique<ParticleGoalPredictor>(model_, ParticleSettings{particles_}, context_.seed);
    path_.reserve(static_cast<std::size_t>(context_.ticks) + 1);
  }
  Vec2 choose_goal(int tick, PlanDebug& debug) override {
    const GoalPrediction& g =
        predictor_->predict_joint(ekf_.mean5(), ekf_.cov5(), ticks_left(context_, tick));
    debug.goal_cov = g.cov;
    debug.particles.assign(g.points.begin(), g.points.end());
    // The path the base keeps clear of: the estimate's mean rolled through the model.
    path_.clear();
    Vec4 z = ekf_.z();
    path_.push_back(z.head<2>());
    for (int k = 0; k < ticks_left(context_, tick); ++k) {
      z = model_.step(z, ekf_.phi());
      path_.push_back(z.head<2>());
    }
    avoid_path_ = &path_;
    return g.mean;
  }

 private:
  int particles_;
  std::unique_ptr<ParticleGoalPredictor> predictor_;
  BalloonModel model_;
  std::vector<Vec2> path_;
};

class OraclePlanner final : public Planner {
 public:
  explicit OraclePlanner(const PlannerSettings& s) : reacher_(s.reacher) {}
  std::string name() const override { return "oracle"; }
  bool needs_truth() const override { return true; }
  void reset(const PlannerContext& context) override {
    if (!context.rollout) throw std::invalid_argument("oracle: the context has no engine rollout");
    context_ = context;
    reacher_.reset(context);
  }
  Vec4 plan(const PlannerInput& in, PlanDebug& debug) override {
    if (!in.truth) throw std::logic_error("oracle: the loop gave no true state");
    const Vec2 goal = context_.rollout(*in.truth, ticks_left(context_, in.tick), &path_).head<2>();
    return reacher_.act(in.tick, in.robot, faulty_goal(in, goal), debug, &path_);
  }

 private:
  PlannerContext context_;
  GoalReacher reacher_;
  std::vector<Vec2> path_;  // the true balloon's future, ticks t..T
};

}  // namespace

const std::vector<std::string>& planner_names() {
  static const std::vector<std::string> names = {"naive", "ekf", "ekf-pf", "oracle"};
  return names;
}

std::unique_ptr<Planner> make_planner(const std::string& name) { return make_planner(name, PlannerSettings{}); }

std::unique_ptr<Planner> make_planner(const std::string& name, const PlannerSettings& settings) {
  if (name == "naive") return std::make_unique<NaivePlanner>(settings);
  if (name == "ekf") return std::make_unique<EkfPlanner>(settings);
  if (name == "ekf-pf") return std::make_unique<EkfPfPlanner>(settings);
  if (name == "oracle") return std::make_unique<OraclePlanner>(settings);
  std::string known;
  for (const std::string& n : planner_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown planner '" + name + "' (expected one of: " + known + ")");
}

}  // namespace bc
