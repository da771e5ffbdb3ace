#pragma once
// One fixed-tick loop for run, replay, eval and play (docs/architecture.md):
//   observe -> estimate -> predict -> plan -> act -> wind + world step -> contacts and catch -> record.
// Rendering and logging are done by the caller from the TickRecords this produces.
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "app/sim/drive_planner.hpp"
#include "app/sim/tick_record.hpp"
#include "engine/scene.hpp"
#include "engine/world.hpp"
#include "planning/planners/fault_injection.hpp"
#include "planning/planners/planner.hpp"
#include "planning/planners/planner_settings.hpp"
#include "planning/planners/registry.hpp"

namespace bc {

// Faults injected at given ticks, for the tests of docs/reliability.md: the loop corrupts the
// observation, or the planner is wrapped in a FaultInjectingPlanner that corrupts its own state,
// and the real detection and handling paths run. Empty in a real run.
struct FaultInjection {
  std::set<int> nan_observation_ticks;          // o(t)[0] = NaN
  std::set<int> inf_observation_ticks;          // o(t)[1] = +Inf
  PlannerFaultSchedule planner;                 // the filter's covariance, the solver's goal
};

struct EpisodeOptions {
  std::string planner = "ekf-pf";  // a name of planner_names(); with external_planner, any name for the records
  // The caller plans (the Python environment: a policy of its own or a Planner it drives): no
  // planner is built, and the caller runs each tick with begin_tick() and end_tick().
  bool external_planner = false;
  std::uint64_t seed = 1;
  PlannerSettings planner_settings;  // every planner of the episode is built from these (`--set`)
  bool keep_particles = true;      // copy the predictor's particles into the records (for drawing)
  bool measure_time = true;        // wall-clock tick_ms; off gives 0 so logs are byte-reproducible
  FaultInjection faults;           // test hook; empty in a real run
  std::optional<NoiseRedraw> redraw;  // none: the seed's own noise throughout
};

// The robot's knowledge of the episode, for a planner: built from the scene and the world's told phi.
// The oracle's rollout runs on `oracle_world`, which must outlive the context's use.
PlannerContext make_planner_context(const Scene& scene, const World& world, BalloonOnlyWorld& oracle_world);

// The robot is the scene's drive (robot.drive): its planners are Planner<HolonomicArm> or
// Planner<DifferentialArm>, behind a DrivePlanner.
class Episode {
 public:
  // Throws std::invalid_argument (listing the names) for an unknown planner.
  Episode(const Scene& scene, const EpisodeOptions& options);
  ~Episode();

  const Scene& scene() const { return scene_; }
  const World& world() const { return *world_; }
  int tick() const { return world_->tick(); }
  int ticks() const { return world_->ticks(); }
  bool done() const { return world_->done(); }
  // Why the last observation drawn (begin_tick) is missing, if it is (kNone: it is not).
  ObservationLoss observation_lost() const { return lost_; }
  const std::string& planner_name() const { return planner_name_; }

  // Switches the planner from this tick on; its filter starts afresh from the next observation.
  void set_planner(const std::string& name);

  // Runs one tick from state t and returns its record: the state t, the observation o(t), the
  // planner's belief and plan, and the control u(t) it applied. With `manual`, that command
  // (clamped to the drive's limits: [ax, ay, ddtheta1, ddtheta2] for a holonomic base, [a, alpha,
  // ddtheta1, ddtheta2] for a differential one) replaces the planner's, which still runs for its
  // overlays.
  // Throws std::logic_error for an episode with an external planner.
  const TickRecord& step(const std::optional<Eigen::Vector4d>& manual = std::nullopt);

  // The two halves of step(), for a caller that plans itself. begin_tick draws o(t) and returns what
  // the robot may know at tick t (the truth only for a planner that needs it); call it once per tick,
  // before done(). end_tick applies u (clamped to the drive's limits) as chosen with `belief` (null:
  // none, as for a policy with no filter) after `plan_ms` of planning, steps the world and returns
  // the tick's record, whose mode is `mode` (auto | manual).
  const DrivePlannerInput& begin_tick(bool with_truth = false);
  const TickRecord& end_tick(const Eigen::Vector4d& u, const Belief* belief, double plan_ms, const char* mode);

  // What the robot knows of this episode, for a planner the caller drives (valid while the episode lives).
  PlannerContext planner_context() const;
  // u clamped to the drive's limits.
  Eigen::Vector4d clamp(const Eigen::Vector4d& u) const;

  // The record of the current state without stepping (at T: the final state, control zero).
  TickRecord final_record() const;

  // The episode's result so far (final once done()).
  EpisodeSummary summary() const;

 private:
  TickRecord base_record() const;
  const TickRecord& finish_tick(const Eigen::Vector4d& u, const Belief* belief, double ms, const char* mode);

  Scene scene_;
  EpisodeOptions options_;
  std::unique_ptr<World> world_;
  std::unique_ptr<BalloonOnlyWorld> oracle_world_;
  std::unique_ptr<DrivePlanner> planner_;  // null with an external planner
  std::string planner_name_;
  Eigen::Vector4d control_limit_;
  DrivePlannerInput input_;
  ObservationLoss lost_ = ObservationLoss::kNone;  // why input_ has no observation, if it has none
  TickRecord record_;
  std::vector<double> tick_ms_;
  std::vector<double> p_catch_;  // per tick, NaN where the planner gave none
  double nees_sum_ = 0.0;
  int nees_count_ = 0;
  int rejected_ = 0;
  FaultCounts faults_;
};

// Runs a whole episode headless and returns its summary; `on_tick` (if set) sees every record,
// t = 0..T-1 and then the final state T.
EpisodeSummary run_episode(const Scene& scene, const EpisodeOptions& options,
                           const std::function<void(const TickRecord&)>& on_tick = {});

// NEES of an estimate against the truth: (z - z_hat)^T Sigma^-1 (z - z_hat), by an LDLT solve.
double nees(const Vec4& truth, const Vec4& estimate, const Mat4& cov);

}  // namespace bc
