#include "app/sim/env_episode.hpp"

#include <cmath>
#include <stdexcept>

namespace bc {

EnvEpisode::EnvEpisode(const Scene& scene, const EnvSettings& settings)
    : scene_(scene),
      settings_(settings),
      control_limit_(with_robot_model(scene_.robot, scene_.dt,
                                      [](const auto& model) { return Eigen::Vector4d(model.control_limit()); })) {
  layout_.robot_states = robot_state_size(scene_.robot.drive);
}

EnvEpisode::~EnvEpisode() = default;

void EnvEpisode::reset(std::uint64_t seed, const std::string& planner, const std::optional<NoiseRedraw>& redraw) {
  EpisodeOptions eo;
  eo.redraw = redraw;
  eo.planner = planner;
  eo.external_planner = true;
  eo.seed = seed;
  eo.keep_particles = settings_.keep_particles;
  eo.measure_time = true;
  episode_ = std::make_unique<Episode>(scene_, eo);
  belief_ = nullptr;
  last_ = TickRecord{};
  ++episodes_;
  draw_observation();
}

void EnvEpisode::draw_observation() {
  // The truth goes along for a planner that needs it (the oracle); the observation vector never
  // carries it.
  input_ = episode_->begin_tick(/*with_truth=*/true);
}

void EnvEpisode::set_belief(const Belief* belief, double plan_ms, const Eigen::Vector4d& command) {
  belief_ = belief;
  plan_ms_ = plan_ms;
  planned_ = command;
}

double EnvEpisode::step(const Eigen::Vector4d& u) {
  if (!episode_) throw std::logic_error("step() before reset()");
  if (episode_->done()) throw std::logic_error("step() after the episode ended at T; call reset()");
  const bool planned = belief_ != nullptr && u == planned_;
  last_ = episode_->end_tick(u, belief_, planned ? plan_ms_ : 0.0, planned ? "auto" : "manual");
  belief_ = nullptr;
  const World& w = episode_->world();
  double reward = 0.0;
  if (settings_.reward == RewardRule::kDense) reward -= w.distance() * scene_.dt;
  if (episode_->done()) {
    if (w.distance() <= scene_.catch_radius) reward += 1.0;
  } else {
    draw_observation();
  }
  return reward;
}

TickRecord EnvEpisode::current_record() const {
  TickRecord r = episode_->final_record();
  if (episode_->done()) return r;
  r.observation = input_.observation;
  if (belief_) {
    // The planner has acted for t: the frame `balloon run` draws for tick t.
    r.has_estimate = belief_->has_estimate;
    r.estimate = belief_->estimate;
    r.cov = belief_->cov;
    r.goal = belief_->goal;
    if (settings_.keep_particles) r.particles = belief_->particles;
    r.ee_path = belief_->ee_path;
    r.mode = "auto";
    r.tick_ms = plan_ms_;
    return r;
  }
  r.has_estimate = last_.has_estimate;
  r.estimate = last_.estimate;
  r.cov = last_.cov;
  r.goal = last_.goal;
  r.particles = last_.particles;
  r.ee_path = last_.ee_path;
  r.mode = last_.mode;
  return r;
}

void EnvEpisode::observation(double* out) const {
  const World& w = episode_->world();
  const RobotState x = w.robot();
  const int n = layout_.robot_states;
  for (int i = 0; i < n; ++i) out[i] = x[i];
  // At T no observation is drawn of the final state (as in `balloon run`): o(T - 1) stays.
  for (int i = 0; i < 4; ++i) out[layout_.observation() + i] = input_.observation[i];
  out[layout_.phi_told()] = w.phi_told();
  out[layout_.time_left()] = (w.ticks() - w.tick()) * scene_.dt;
}

EpisodeSummary run_policy_episode(const Scene& scene, std::uint64_t seed, const std::string& name, const Policy& policy,
                                  const std::optional<NoiseRedraw>& redraw) {
  EnvEpisode env(scene, EnvSettings{});
  env.reset(seed, name, redraw);
  double obs[kMaxRobotStates + 6];
  const int n = env.layout().size();
  while (!env.done()) {
    env.observation(obs);
    env.step(policy(obs, n));
  }
  return env.summary();
}

void input_from_observation(const double* obs, const ObservationLayout& layout, int ticks, double dt,
                            DrivePlannerInput& out) {
  const double left = obs[layout.time_left()] / dt;
  if (!std::isfinite(left)) throw std::invalid_argument("observation: the time left is not finite");
  out.tick = ticks - static_cast<int>(std::lround(left));
  out.robot.resize(layout.robot_states);
  for (int i = 0; i < layout.robot_states; ++i) out.robot[i] = obs[i];
  for (int i = 0; i < 4; ++i) out.observation[i] = obs[layout.observation() + i];
  // The environment gives a lost observation (dropout, occlusion) as NaN throughout, as the world
  // does; a NaN in some entries only is an observation, which the filters reject as a fault.
  out.observed = !out.observation.array().isNaN().all();
}

}  // namespace bc
