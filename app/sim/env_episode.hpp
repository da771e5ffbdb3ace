#pragma once
// The episode loop seen as a reinforcement-learning environment (the Python package's
// BalloonCatchEnv, docs/python.md): reset from a seed, step with a command, and the observation as a
// flat vector of what the robot knows. It is the Episode of `balloon run` with an external planner,
// so that `reset(seed)` starts exactly the episode of `balloon run --seed` (the same start, phi told,
// observation noise and gusts) and the records, the log and the summary are the run's.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "app/sim/episode.hpp"
#include "engine/scene.hpp"
#include "planning/planners/planner.hpp"

namespace bc {

// The observation vector at tick t, for a robot state of n entries (8 holonomic, 9 differential):
//   [0, n)      x(t), the robot's own state (the drive's layout, docs/architecture.md)
//   [n, n+4)    o(t) = [x, y, vx, vy] of the balloon, noisy (a position-only sensor: vx, vy NaN)
//   n + 4       phi told (constant over the episode)
//   n + 5       time left, s: (T - t) dt
struct ObservationLayout {
  int robot_states = 8;
  int observation() const { return robot_states; }
  int phi_told() const { return robot_states + 4; }
  int time_left() const { return robot_states + 5; }
  int size() const { return robot_states + 6; }
};

enum class RewardRule {
  kSparse,  // the paper's: 1 on the step that reaches T if d(T) <= catch_radius, else 0
  kDense,   // the sparse reward plus -d(t+1) dt on every step (distance integrated over time)
};

struct EnvSettings {
  RewardRule reward = RewardRule::kSparse;
  bool keep_particles = false;  // copy the predictor's particles into the records (a log or video asks)
};

class EnvEpisode {
 public:
  EnvEpisode(const Scene& scene, const EnvSettings& settings);
  ~EnvEpisode();
  EnvEpisode(const EnvEpisode&) = delete;
  EnvEpisode& operator=(const EnvEpisode&) = delete;

  const Scene& scene() const { return scene_; }
  const ObservationLayout& layout() const { return layout_; }
  const Eigen::Vector4d& control_limit() const { return control_limit_; }
  EnvSettings& settings() { return settings_; }

  // Starts the episode of seed `seed` and draws o(0). `planner` names who chooses the commands in
  // the records and the summary (a Planner's name, or "policy"). `redraw`: the seed's episode up to
  // its tick, then other noise (NoiseRedraw, `balloon eval --redraw`).
  void reset(std::uint64_t seed, const std::string& planner, const std::optional<NoiseRedraw>& redraw = std::nullopt);
  bool started() const { return episode_ != nullptr; }
  bool done() const { return episode_ && episode_->done(); }
  int tick() const { return episode_ ? episode_->tick() : 0; }

  // The command of the coming step was chosen with this belief (an EnvPlanner's), after `plan_ms` of
  // planning, as `command`: the record of the step then carries the belief, and its mode is `auto`
  // if the step applies that command. Cleared by every step.
  void set_belief(const Belief* belief, double plan_ms, const Eigen::Vector4d& command);

  // Applies u (clamped to the drive's limits) at tick t, steps the world, draws o(t+1) (also at T,
  // so that the last observation is of the final state) and returns the reward. Throws
  // std::logic_error when no episode runs (before reset, or after T).
  double step(const Eigen::Vector4d& u);

  // The observation of the current tick, layout() entries.
  void observation(double* out) const;
  // What the robot may know now, as a planner takes it (the observation's parts, and the truth
  // when asked: the oracle's).
  const DrivePlannerInput& input() const { return input_; }

  // The record of the last step (state t, o(t), the belief and u(t)), and the final state's at T.
  const TickRecord& last_record() const { return last_; }
  TickRecord final_record() const { return episode_->final_record(); }
  // The current state t as a frame shows it: the final record at T; before T the state t with o(t)
  // and the belief of set_belief (a planner that has acted for t: the frame `balloon run` draws for
  // tick t), else of the last step.
  TickRecord current_record() const;
  // Resets so far: a planner checks it follows the episode it was reset for.
  std::uint64_t episodes() const { return episodes_; }
  EpisodeSummary summary() const { return episode_->summary(); }
  const Episode& episode() const { return *episode_; }
  Episode& episode() { return *episode_; }

 private:
  void draw_observation();

  Scene scene_;
  EnvSettings settings_;
  ObservationLayout layout_;
  Eigen::Vector4d control_limit_;
  std::unique_ptr<Episode> episode_;
  DrivePlannerInput input_;           // o(t), x(t): the observation's source
  TickRecord last_;                   // a copy: the episode's own record is the next tick's by now
  const Belief* belief_ = nullptr;
  double plan_ms_ = 0.0;
  Eigen::Vector4d planned_ = Eigen::Vector4d::Zero();
  std::uint64_t episodes_ = 0;
};

// A whole episode of seed `seed` driven by `policy` (the observation, layout().size() entries ->
// the command), recorded as `name`: the summary `balloon eval` takes from run_episode.
using Policy = std::function<Eigen::Vector4d(const double* observation, int size)>;
EpisodeSummary run_policy_episode(const Scene& scene, std::uint64_t seed, const std::string& name, const Policy& policy,
                                  const std::optional<NoiseRedraw>& redraw = std::nullopt);

// Builds what a planner takes from an observation vector of `layout` at an episode of T ticks and
// tick length dt: tick = T - round(time_left / dt), the observation and the robot state.
void input_from_observation(const double* obs, const ObservationLayout& layout, int ticks, double dt,
                            DrivePlannerInput& out);

}  // namespace bc
