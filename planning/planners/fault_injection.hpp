#pragma once
// Faults a test injects into a planner at given ticks, so that the real detection and handling paths
// run (docs/reliability.md): a decorator around any planner, outside the production interface. The
// faults reach inside through FaultTarget, which the shipped planners implement.
#include <memory>
#include <set>
#include <string>

#include "planning/planners/planner.hpp"

namespace bc {

class FaultTarget {
 public:
  virtual ~FaultTarget() = default;
  // The filter's Sigma loses positive definiteness before the next plan (a position correlation of
  // 2, as rounding could leave it): its next step must repair it. No filter: nothing.
  virtual void corrupt_covariance() = 0;
  // The goal handed to the solver at the next plan is NaN, as from a diverged predictor: the solve
  // fails and the previous plan is kept.
  virtual void corrupt_next_goal() = 0;
};

struct PlannerFaultSchedule {
  std::set<int> indefinite_covariance_ticks;  // FaultTarget::corrupt_covariance before these ticks' plans
  std::set<int> nan_goal_ticks;               // FaultTarget::corrupt_next_goal
  bool empty() const { return indefinite_covariance_ticks.empty() && nan_goal_ticks.empty(); }
};

template <class Robot>
class FaultInjectingPlanner final : public Planner<Robot> {
 public:
  // Throws std::invalid_argument if faults are scheduled and the planner is no FaultTarget.
  FaultInjectingPlanner(std::unique_ptr<Planner<Robot>> inner, PlannerFaultSchedule faults)
      : inner_(std::move(inner)), faults_(std::move(faults)), target_(dynamic_cast<FaultTarget*>(inner_.get())) {
    if (!target_ && !faults_.empty()) throw std::invalid_argument(inner_->name() + ": takes no injected faults");
  }
  std::string name() const override { return inner_->name(); }
  bool needs_truth() const override { return inner_->needs_truth(); }
  void reset(const PlannerContext& context) override { inner_->reset(context); }
  const PlanResult<Robot>& plan(const PlannerInput<Robot>& input) override {
    if (faults_.indefinite_covariance_ticks.count(input.tick)) target_->corrupt_covariance();
    if (faults_.nan_goal_ticks.count(input.tick)) target_->corrupt_next_goal();
    return inner_->plan(input);
  }

 private:
  std::unique_ptr<Planner<Robot>> inner_;
  PlannerFaultSchedule faults_;
  FaultTarget* target_;
};

}  // namespace bc
