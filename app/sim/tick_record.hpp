#pragma once
// What one tick of an episode leaves behind: the data of one log line (docs/recording-format.md) and
// everything the renderer draws. Replay rebuilds frames from these records alone.
#include <optional>
#include <string>
#include <vector>

#include "engine/world.hpp"
#include "planning/model/robot_state.hpp"
#include "planning/model/types.hpp"

namespace bc {

// The numerical faults met at one tick (docs/reliability.md): each was detected and handled, and the
// episode went on.
struct TickFaults {
  bool observation_rejected = false;  // o(t) was non-finite or failed the filter's gate: not used
  int covariance_repairs = 0;         // Sigma was not positive definite and was repaired
  bool solver_failed = false;         // the iLQR solve failed: the previous plan, shifted, was kept
  bool solver_converged = true;       // false when the solve stopped at its iteration or time limit
};

// The faults of an episode, counted over its ticks.
struct FaultCounts {
  int observations_rejected = 0;
  int covariance_repairs = 0;
  int solver_failures = 0;
  int solver_not_converged = 0;       // solves that stopped at a limit without failing
};

struct TickRecord {
  int tick = 0;                    // t: the state index this record shows, 0..T
  double t = 0.0;                  // tick * dt, s
  std::string planner;             // the planner that chose `control`
  std::string mode = "auto";       // auto | manual (play)
  Vec4 balloon = Vec4::Zero();     // truth z(t)
  Vec4 observation = Vec4::Zero(); // o(t); NaN when lost
  ObservationLoss observation_lost = ObservationLoss::kNone;  // why there was no o(t), if none
  bool has_estimate = false;       // false for planners without a filter (naive, oracle)
  Vec4 estimate = Vec4::Zero();    // z_hat(t)
  Mat4 cov = Mat4::Zero();         // Sigma(t)
  Vec2 goal = Vec2::Zero();        // the goal planned for at T
  std::vector<Vec2> particles;     // predicted final positions (logged only when asked)
  std::vector<Vec2> ee_path;       // planned end-effector path
  std::optional<double> p_catch;   // the planner's predicted probability of a catch at T; none without a predictor
  RobotState robot = RobotState::Zero(HolonomicArm::kStates);  // x(t): 8 entries, or 9 for a differential base
  Eigen::Vector4d control = Eigen::Vector4d::Zero();  // u(t) applied from this state
  Vec2 ee = Vec2::Zero();          // FK_E(x(t))
  double distance = 0.0;           // |ee - balloon position|
  bool caught = false;             // d <= catch_radius at some tick <= this one
  ContactCounts contacts;          // cumulative contacts that began up to this tick
  double tick_ms = 0.0;            // wall time of estimate + predict + plan, ms
  TickFaults faults;               // none on the final state
  double phi_told = 0.0;
  double phi_true = 0.0;
};

struct EpisodeSummary {
  std::string scene;
  std::string planner;
  std::uint64_t seed = 0;
  int ticks = 0;
  double epsilon = 0.0;            // d(T)
  bool success = false;            // epsilon <= catch_radius
  std::optional<int> caught_at;    // first tick with d <= catch_radius
  ContactCounts contacts;
  double tick_ms_median = 0.0;
  double tick_ms_p99 = 0.0;
  std::optional<double> nees_mean; // average NEES of the filter against the truth, if it has one
  int observations_rejected = 0;
  FaultCounts faults;              // faults.observations_rejected == observations_rejected
  // The planner's p_catch at each tick 0..ticks-1, NaN where it gave none (not in the log's summary
  // line: the tick lines carry it; the evaluation keeps the ticks of its calibration).
  std::vector<double> p_catch;
  bool interrupted = false;        // stopped early by SIGINT / SIGTERM
};

}  // namespace bc
