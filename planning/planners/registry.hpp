#pragma once
// The planners by name: one table (name, one-line description, factory) that drives make_planner,
// the list of names, the command line's help and the evaluation's defaults. The shipped planners
// are builtin_planners<Robot>(); a registry of one's own adds entries to a copy of it.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "planning/planners/planner.hpp"
#include "planning/planners/planner_settings.hpp"

namespace bc {

template <class Robot>
struct PlannerEntry {
  std::string name;         // e.g. "ekf-pf"
  std::string description;  // one line: what it plans to
  std::function<std::unique_ptr<Planner<Robot>>(const PlannerSettings&)> make;
};

template <class Robot>
class PlannerRegistry {
 public:
  PlannerRegistry() = default;
  explicit PlannerRegistry(std::vector<PlannerEntry<Robot>> entries) {
    for (PlannerEntry<Robot>& e : entries) add(std::move(e));
  }
  // Throws std::invalid_argument for a name already taken or empty, or an entry without a factory.
  void add(PlannerEntry<Robot> entry) {
    if (entry.name.empty() || !entry.make) throw std::invalid_argument("planner entry: a name and a factory are needed");
    if (find(entry.name)) throw std::invalid_argument("planner '" + entry.name + "' is registered already");
    entries_.push_back(std::move(entry));
  }
  const std::vector<PlannerEntry<Robot>>& entries() const { return entries_; }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : entries_) out.push_back(e.name);
    return out;
  }
  const PlannerEntry<Robot>* find(const std::string& name) const {
    for (const auto& e : entries_)
      if (e.name == name) return &e;
    return nullptr;
  }
  // The planner of that name; throws std::invalid_argument listing the known names if unknown.
  std::unique_ptr<Planner<Robot>> make(const std::string& name, const PlannerSettings& settings = PlannerSettings{}) const {
    if (const PlannerEntry<Robot>* e = find(name)) return e->make(settings);
    std::string known;
    for (const auto& e : entries_) known += (known.empty() ? "" : ", ") + e.name;
    throw std::invalid_argument("unknown planner '" + name + "' (expected one of: " + known + ")");
  }

 private:
  std::vector<PlannerEntry<Robot>> entries_;
};

// naive, ekf, ekf-pf and oracle, in the evaluation's order, for the shipped robot models.
template <class Robot>
const PlannerRegistry<Robot>& builtin_planners();
extern template const PlannerRegistry<HolonomicArm>& builtin_planners<HolonomicArm>();
extern template const PlannerRegistry<DifferentialArm>& builtin_planners<DifferentialArm>();

// The shipped planners' names, the same for every robot model.
const std::vector<std::string>& planner_names();

// builtin_planners<Robot>().make(name, settings).
template <class Robot = HolonomicArm>
std::unique_ptr<Planner<Robot>> make_planner(const std::string& name, const PlannerSettings& settings = PlannerSettings{}) {
  return builtin_planners<Robot>().make(name, settings);
}

}  // namespace bc
