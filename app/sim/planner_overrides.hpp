#pragma once
// `--set NAME=VALUE` (run, play, eval; docs/commands.md) as text: parsed into the planners'
// setting overrides (planning/planners/planner_settings.hpp), printed back, and the table of
// `balloon settings`.
#include <optional>
#include <string>
#include <vector>

#include "planning/planners/planner_settings.hpp"

namespace bc {

// Parses the items in order and checks them all (names, ranges, no name twice, as
// planner_settings does); on success fills `overrides` and returns nothing, else one line naming the
// item and what was expected, e.g. "--set 'solver.iterations=1.5': solver.iterations: 1.5 is not a
// whole number (expected one in [1, 1000])".
std::optional<std::string> parse_overrides(const std::vector<std::string>& items,
                                           std::vector<SettingOverride>& overrides);

// What planner_settings would refuse in `overrides`, as one line; nothing when they are good.
std::optional<std::string> overrides_problem(const std::vector<SettingOverride>& overrides);

// "solver.iterations=7 predictor.particles=100"; empty for none.
std::string overrides_text(const std::vector<SettingOverride>& overrides);

// "planner settings: solver.iterations=7 (the rest at their defaults)": the note of run, play and
// the eval table when settings were given.
std::string settings_note(const std::vector<SettingOverride>& overrides);

// {"solver.iterations":7,"cost.w_reach":10}: the overrides as a JSON object, in their order (the
// names are the table's, plain ASCII; the values JSON numbers). "{}" for none.
std::string overrides_json(const std::vector<SettingOverride>& overrides);

// `balloon settings`: one line per setting, its default, range and meaning.
std::string settings_table();

}  // namespace bc
