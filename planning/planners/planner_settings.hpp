#pragma once
// The planners' tunable settings, by name, for ablations: `balloon run|play|eval --set NAME=VALUE`
// (docs/commands.md) changes one of them without a rebuild. The defaults are the release's; each
// setting names the field it sets, its unit and its range, and the planners that read it.
#include <memory>
#include <string>
#include <vector>

#include "planning/estimation/catch_probability.hpp"
#include "planning/estimation/ekf.hpp"
#include "planning/estimation/goal_predictor.hpp"
#include "planning/planners/goal_reacher.hpp"

namespace bc {

// Everything `make_planner` builds a planner from. Default-constructed: the release's planners.
struct PlannerSettings {
  GoalReacherSettings reacher;  // the iLQR solver and its schedule (every planner)
  // The forward particle filter (ekf-pf): the predictor's particles, and a cloud re-weighted to the
  // next ticks' beliefs while its effective sample size stays at least a tenth of them
  // (docs/benchmarks.md).
  ParticleSettings predictor = [] {
    ParticleSettings p;
    p.reuse_min_ess = 0.1;
    return p;
  }();
  // The filter (ekf, ekf-pf). Its turbulence, observation noise and phi noise are the scene's,
  // set when an episode starts; the rest is taken from here.
  EkfSettings filter;
  // The forecast of a catch at T (ekf-pf's p_catch); it does not change the commands.
  CatchProbabilitySettings catch_probability;
};

// One setting: a number, range-checked, read and written through the two functions.
struct PlannerParameter {
  const char* name;     // e.g. "solver.iterations"
  const char* meaning;  // one line, with the unit and the planners that read it
  bool integer;         // a whole number
  double min, max;      // the accepted range, both ends included
  double (*get)(const PlannerSettings&);
  void (*set)(PlannerSettings&, double);
};

// Every setting, in the order of docs/commands.md.
const std::vector<PlannerParameter>& planner_parameters();
// The setting of that name, or nullptr.
const PlannerParameter* find_planner_parameter(const std::string& name);

// A setting's value, bound or default as text: whole numbers in full ("100000", not "1e+05"),
// others in their shortest round-trip form ("0.05", "1e-12", "-inf").
std::string setting_value_text(double v);
// A setting's accepted range as text: "[1, 1000]".
std::string setting_range_text(const PlannerParameter& p);

// NAME = VALUE, as given on the command line (VALUE already a number).
struct SettingOverride {
  std::string name;
  double value = 0.0;
};

// The defaults with the overrides applied in order. Throws std::invalid_argument, naming the
// setting and what was expected, for an unknown name, a name given twice, a value out of range or
// a fraction for a whole number.
PlannerSettings planner_settings(const std::vector<SettingOverride>& overrides);

}  // namespace bc
