#include "app/sim/planner_overrides.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "app/io/text.hpp"
#include "engine/scene_loader.hpp"

namespace bc {
namespace {

// "(did you mean 'x'?)" for a near miss (the scene loader's rule), else a pointer to the list.
std::string suggestion(const std::string& got) {
  std::vector<std::string> names;
  for (const PlannerParameter& p : planner_parameters()) names.emplace_back(p.name);
  if (const auto best = near_miss(got, names)) return "(did you mean '" + *best + "'?)";
  return "(`balloon settings` lists them)";
}

// The whole of `text` as a finite number, or nothing ("", "7x", "nan", "inf" are not numbers).
std::optional<double> parse_number(const std::string& text) {
  if (text.empty() || text.size() > 64) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

std::optional<std::string> parse_overrides(const std::vector<std::string>& items,
                                           std::vector<SettingOverride>& overrides) {
  std::vector<SettingOverride> parsed;
  for (const std::string& item : items) {
    const std::string quoted = "--set '" + printable(item, 80) + "': ";
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) return quoted + "expected NAME=VALUE (`balloon settings` lists the names)";
    const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
    if (!find_planner_parameter(name)) return quoted + "unknown setting '" + printable(name, 60) + "' " + suggestion(name);
    const std::optional<double> v = parse_number(value);
    if (!v) return quoted + "'" + printable(value, 40) + "' is not a number";
    parsed.push_back({name, *v});
    // This item's range, and that its name is new.
    if (const auto problem = overrides_problem(parsed)) return quoted + *problem;
  }
  overrides = parsed;
  return std::nullopt;
}

std::optional<std::string> overrides_problem(const std::vector<SettingOverride>& overrides) {
  try {
    (void)planner_settings(overrides);
  } catch (const std::invalid_argument& e) {
    return one_line(e.what());
  }
  return std::nullopt;
}

std::string overrides_text(const std::vector<SettingOverride>& overrides) {
  std::string s;
  for (const SettingOverride& o : overrides) s += (s.empty() ? "" : " ") + o.name + "=" + setting_value_text(o.value);
  return s;
}

std::string settings_note(const std::vector<SettingOverride>& overrides) {
  return "planner settings: " + overrides_text(overrides) + " (the rest at their defaults)";
}

std::string overrides_json(const std::vector<SettingOverride>& overrides) {
  std::string s = "{";
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    s += (i ? ",\"" : "\"") + overrides[i].name + "\":" + setting_value_text(overrides[i].value);
  }
  return s + "}";
}

std::string settings_table() {
  const PlannerSettings defaults;
  std::size_t width = 0;
  for (const PlannerParameter& p : planner_parameters()) width = std::max(width, std::string(p.name).size());
  std::string out;
  for (const PlannerParameter& p : planner_parameters()) {
    std::string name = p.name;
    name.resize(width, ' ');
    std::string value = setting_value_text(p.get(defaults));
    value.resize(std::max<std::size_t>(value.size(), 8), ' ');
    std::string range_col = setting_range_text(p);
    range_col.resize(std::max<std::size_t>(range_col.size(), 14), ' ');
    out += name + "  " + value + "  " + range_col + "  " + p.meaning + "\n";
  }
  return out;
}

}  // namespace bc
