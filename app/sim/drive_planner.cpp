#include "app/sim/drive_planner.hpp"

#include <type_traits>

#include "planning/planners/registry.hpp"

namespace bc {
namespace {

template <class Robot>
class ModelPlanner final : public DrivePlanner {
 public:
  ModelPlanner(const Robot& model, std::unique_ptr<Planner<Robot>> planner)
      : model_(model), planner_(std::move(planner)) {}

  bool needs_truth() const override { return planner_->needs_truth(); }
  void reset(const PlannerContext& context) override { planner_->reset(context); }

  DrivePlan plan(const DrivePlannerInput& input) override {
    // Reused: the input keeps no heap storage, and a tick then copies a few numbers.
    in_.tick = input.tick;
    in_.observation = input.observation;
    in_.observed = input.observed;
    in_.robot = input.robot;
    in_.truth = input.truth;
    const PlanResult<Robot>& r = planner_->plan(in_);
    return DrivePlan{r.command, &r.belief};
  }

  Vec4 clamp(const Vec4& u) const override { return model_.clamp(u); }

 private:
  Robot model_;
  std::unique_ptr<Planner<Robot>> planner_;
  PlannerInput<Robot> in_;
};

}  // namespace

std::unique_ptr<DrivePlanner> make_drive_planner(const RobotParams& robot, double dt, const std::string& name,
                                                 const PlannerSettings& settings, const PlannerFaultSchedule& faults) {
  return with_robot_model(robot, dt, [&](const auto& model) -> std::unique_ptr<DrivePlanner> {
    using Robot = std::decay_t<decltype(model)>;
    std::unique_ptr<Planner<Robot>> p = make_planner<Robot>(name, settings);
    if (!faults.empty()) p = std::make_unique<FaultInjectingPlanner<Robot>>(std::move(p), faults);
    return std::make_unique<ModelPlanner<Robot>>(model, std::move(p));
  });
}

}  // namespace bc
