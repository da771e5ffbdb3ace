#pragma once
// The planner of an episode behind one interface whatever the scene's drive: a Planner<HolonomicArm>
// or a Planner<DifferentialArm> made by make_planner<Robot>, with the conversions between the world's
// RobotState and the model's fixed-size State. The Episode holds one and stays a plain class.
#include <memory>
#include <optional>
#include <string>

#include "planning/model/robot_state.hpp"
#include "planning/model/types.hpp"
#include "planning/planners/fault_injection.hpp"
#include "planning/planners/planner.hpp"
#include "planning/planners/planner_context.hpp"
#include "planning/planners/planner_settings.hpp"

namespace bc {

// What the robot may know at one tick, for either drive (PlannerInput with the world's state).
struct DrivePlannerInput {
  int tick = 0;
  Vec4 observation = Vec4::Zero();
  bool observed = true;         // PlannerInput::observed
  RobotState robot;             // of the drive's size
  std::optional<Vec4> truth;    // the oracle's only
};

// A planner's command (within the drive's limits) and belief at one tick: valid until the next plan.
struct DrivePlan {
  Vec4 command = Vec4::Zero();
  const Belief* belief = nullptr;
};

class DrivePlanner {
 public:
  virtual ~DrivePlanner() = default;
  virtual bool needs_truth() const = 0;
  // Planner::reset: throws PlannerContextError for a context it cannot plan with.
  virtual void reset(const PlannerContext& context) = 0;
  virtual DrivePlan plan(const DrivePlannerInput& input) = 0;
  // u clamped to the drive's limits (the robot model's clamp).
  virtual Vec4 clamp(const Vec4& u) const = 0;
};

// The planner `name` for the robot of `robot`'s drive, wrapped in a FaultInjectingPlanner when
// `faults` is not empty. Throws std::invalid_argument (listing the names) for an unknown planner.
std::unique_ptr<DrivePlanner> make_drive_planner(const RobotParams& robot, double dt, const std::string& name,
                                                 const PlannerSettings& settings, const PlannerFaultSchedule& faults);

}  // namespace bc
