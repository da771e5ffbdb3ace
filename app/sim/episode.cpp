#include "app/sim/episode.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "app/sim/percentile.hpp"

namespace bc {

double nees(const Vec4& truth, const Vec4& estimate, const Mat4& cov) {
  const Vec4 e = truth - estimate;
  return e.dot(cov.ldlt().solve(e));
}

PlannerContext make_planner_context(const Scene& scene, const World& world, BalloonOnlyWorld& oracle_world) {
  PlannerContext c;
  c.dt = scene.dt;
  c.ticks = scene.ticks();
  c.robot = scene.robot;
  c.wind = make_wind_field(scene);
  c.map = make_balloon_map(scene);
  c.observation_noise = scene.observation_noise;
  c.measures = scene.measures;
  c.phi_told = world.phi_told();
  c.phi_noise = scene.wind.phi_noise;
  c.turbulence = scene.wind.turbulence;
  c.catch_radius = scene.catch_radius;
  c.seed = world.seed();
  c.phi_true = world.phi_true();
  const double phi = world.phi_true();
  c.rollout = [&oracle_world, phi](const Vec4& z, int ticks, std::vector<Vec2>* path) {
    return oracle_world.rollout(z, phi, ticks, path);
  };
  return c;
}

Episode::Episode(const Scene& scene, const EpisodeOptions& options)
    : scene_(scene),
      options_(options),
      world_(std::make_unique<World>(scene_, options.seed)),
      oracle_world_(std::make_unique<BalloonOnlyWorld>(scene_)),
      control_limit_(with_robot_model(scene_.robot, scene_.dt,
                                      [](const auto& model) { return Eigen::Vector4d(model.control_limit()); })) {
  if (options.redraw)
    if (const auto p = redraw_problem(*options.redraw, ticks())) throw std::invalid_argument("Episode: redraw: " + *p);
  if (options.external_planner)
    planner_name_ = options.planner;
  else
    set_planner(options.planner);
  tick_ms_.reserve(static_cast<std::size_t>(ticks()));
  p_catch_.reserve(static_cast<std::size_t>(ticks()));
}

Episode::~Episode() = default;

PlannerContext Episode::planner_context() const {
  return make_planner_context(scene_, *world_, *oracle_world_);
}

Eigen::Vector4d Episode::clamp(const Eigen::Vector4d& u) const {
  return u.cwiseMax(-control_limit_).cwiseMin(control_limit_);
}

void Episode::set_planner(const std::string& name) {
  planner_ = make_drive_planner(scene_.robot, scene_.dt, name, options_.planner_settings, options_.faults.planner);
  planner_->reset(make_planner_context(scene_, *world_, *oracle_world_));
  planner_name_ = name;
}

TickRecord Episode::base_record() const {
  TickRecord r;
  r.tick = world_->tick();
  r.t = r.tick * scene_.dt;
  r.planner = planner_name_;
  r.balloon = world_->balloon();
  r.robot = world_->robot();
  r.ee = world_->end_effector();
  r.distance = world_->distance();
  r.caught = world_->caught_at().has_value();
  r.contacts = world_->contacts();
  r.phi_told = world_->phi_told();
  r.phi_true = world_->phi_true();
  return r;
}

const TickRecord& Episode::step(const std::optional<Eigen::Vector4d>& manual) {
  if (!planner_) throw std::logic_error("Episode::step: the episode's planner is external (use begin_tick/end_tick)");
  const DrivePlannerInput& in = begin_tick(planner_->needs_truth());
  const auto t0 = std::chrono::steady_clock::now();
  const DrivePlan result = planner_->plan(in);
  const auto t1 = std::chrono::steady_clock::now();
  const double ms = options_.measure_time ? std::chrono::duration<double, std::milli>(t1 - t0).count() : 0.0;
  Eigen::Vector4d u = result.command;
  if (manual) u = *manual;
  return finish_tick(planner_->clamp(u), result.belief, ms, manual ? "manual" : "auto");
}

const DrivePlannerInput& Episode::begin_tick(bool with_truth) {
  // A fresh record and debug, each keeping the last tick's vector storage (emptied): a tick then
  // allocates nothing for them.
  {
    TickRecord fresh = base_record();
    fresh.particles.swap(record_.particles);
    fresh.ee_path.swap(record_.ee_path);
    fresh.particles.clear();
    fresh.ee_path.clear();
    record_ = std::move(fresh);
  }
  input_.tick = world_->tick();
  const Observation seen = world_->observe();
  input_.observation = seen.o;
  input_.observed = seen.observed();
  lost_ = seen.lost;
  input_.robot = world_->robot();
  input_.truth.reset();
  if (with_truth) input_.truth = world_->balloon();
  const FaultInjection& f = options_.faults;
  if (f.nan_observation_ticks.count(input_.tick)) input_.observation[0] = std::numeric_limits<double>::quiet_NaN();
  if (f.inf_observation_ticks.count(input_.tick)) input_.observation[1] = std::numeric_limits<double>::infinity();
  return input_;
}

const TickRecord& Episode::end_tick(const Eigen::Vector4d& u, const Belief* belief, double plan_ms, const char* mode) {
  return finish_tick(clamp(u), belief, options_.measure_time ? plan_ms : 0.0, mode);
}

const TickRecord& Episode::finish_tick(const Eigen::Vector4d& u, const Belief* belief, double ms, const char* mode) {
  static const Belief kNoBelief;
  const Belief& b = belief ? *belief : kNoBelief;
  tick_ms_.push_back(ms);
  record_.mode = mode;
  record_.observation = input_.observation;
  record_.observation_lost = lost_;
  record_.has_estimate = b.has_estimate;
  record_.estimate = b.estimate;
  record_.cov = b.cov;
  record_.goal = b.goal;
  if (options_.keep_particles) record_.particles = b.particles;
  record_.ee_path = b.ee_path;
  record_.p_catch = b.p_catch;
  p_catch_.push_back(b.p_catch.value_or(std::numeric_limits<double>::quiet_NaN()));
  record_.control = u;
  record_.tick_ms = ms;
  if (b.observation_rejected) ++rejected_;
  record_.faults.observation_rejected = b.observation_rejected;
  record_.faults.covariance_repairs = b.covariance_repairs;
  record_.faults.solver_failed = b.solver_failed;
  record_.faults.solver_converged = b.solver_converged;
  faults_.covariance_repairs += b.covariance_repairs;
  if (b.solver_failed) ++faults_.solver_failures;
  if (!b.solver_converged && !b.solver_failed) ++faults_.solver_not_converged;
  if (b.has_estimate) {
    const double e = nees(record_.balloon, b.estimate, b.cov);
    if (std::isfinite(e)) {
      nees_sum_ += e;
      ++nees_count_;
    }
  }

  if (options_.redraw && world_->tick() == options_.redraw->tick) world_->redraw_noise(options_.redraw->draw);
  world_->step(u);
  return record_;
}

TickRecord Episode::final_record() const {
  TickRecord r = base_record();
  // The last belief stays on screen at T; there is no observation or command for the final state.
  r.observation = record_.observation;
  r.observation_lost = record_.observation_lost;
  r.has_estimate = record_.has_estimate;
  r.estimate = record_.estimate;
  r.cov = record_.cov;
  r.goal = record_.goal;
  r.particles = record_.particles;
  r.ee_path = record_.ee_path;
  r.p_catch = record_.p_catch;
  r.mode = record_.mode;
  return r;
}

EpisodeSummary Episode::summary() const {
  EpisodeSummary s;
  s.scene = scene_.name;
  s.planner = planner_name_;
  s.seed = options_.seed;
  s.ticks = world_->tick();
  s.epsilon = world_->distance();
  s.success = s.epsilon <= scene_.catch_radius;
  s.caught_at = world_->caught_at();
  s.contacts = world_->contacts();
  // An episode of no ticks spent no time planning.
  s.tick_ms_median = tick_ms_.empty() ? 0.0 : percentile(tick_ms_, 0.5);
  s.tick_ms_p99 = tick_ms_.empty() ? 0.0 : percentile(tick_ms_, 0.99);
  if (nees_count_ > 0) s.nees_mean = nees_sum_ / nees_count_;
  s.observations_rejected = rejected_;
  s.faults = faults_;
  s.faults.observations_rejected = rejected_;
  s.p_catch = p_catch_;
  return s;
}

EpisodeSummary run_episode(const Scene& scene, const EpisodeOptions& options,
                           const std::function<void(const TickRecord&)>& on_tick) {
  Episode episode(scene, options);
  while (!episode.done()) {
    const TickRecord& r = episode.step();
    if (on_tick) on_tick(r);
  }
  if (on_tick) on_tick(episode.final_record());
  return episode.summary();
}

}  // namespace bc
