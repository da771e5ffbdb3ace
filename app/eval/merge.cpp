#include "app/eval/merge.hpp"

#include <algorithm>
#include <stdexcept>

#include "app/io/text.hpp"
#include "app/sim/planner_overrides.hpp"

namespace bc {
namespace eval {
namespace {

// The overrides in name order, as text: two shards run with the same --set items in any order match.
std::string sorted_text(std::vector<SettingOverride> v) {
  std::sort(v.begin(), v.end(), [](const SettingOverride& a, const SettingOverride& b) { return a.name < b.name; });
  return overrides_text(v);
}

// For a message: "'solver.iterations=7'", or "(the defaults)".
std::string settings_phrase(const std::vector<SettingOverride>& v) {
  return v.empty() ? "(the defaults)" : "'" + overrides_text(v) + "'";
}

// For a message: "(redrawn from tick 40, draw 3)", or "(the seeds' own)".
std::string redraw_phrase(const std::optional<NoiseRedraw>& d) {
  if (!d) return "(the seeds' own)";
  return "(redrawn from tick " + std::to_string(d->tick) + ", draw " + std::to_string(d->draw) + ")";
}

}  // namespace

EvalResult merge_results(const std::vector<EvalResult>& shards, const std::vector<std::string>& names) {
  if (shards.empty()) throw std::invalid_argument("no shard files given");
  auto name = [&](std::size_t i) { return i < names.size() ? names[i] : "shard " + std::to_string(i); };
  const EvalResult& ref = shards[0];
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const EvalResult& s = shards[i];
    if (s.interrupted)
      throw std::invalid_argument(name(i) + ": interrupted after " + std::to_string(s.trials_completed()) +
                                  " trials; run that shard again");
    if (i == 0) continue;
    if (s.scene_yaml != ref.scene_yaml)
      throw std::invalid_argument(name(i) + ": scene differs from " + name(0) + " ('" + s.scene + "' vs '" + ref.scene +
                                  "', compared as scene_yaml)");
    if (s.seed != ref.seed)
      throw std::invalid_argument(name(i) + ": seed " + std::to_string(s.seed) + " differs from " + name(0) + "'s " +
                                  std::to_string(ref.seed));
    if (s.trials != ref.trials)
      throw std::invalid_argument(name(i) + ": trials " + std::to_string(s.trials) + " differs from " + name(0) + "'s " +
                                  std::to_string(ref.trials));
    if (sorted_text(s.settings) != sorted_text(ref.settings))
      throw std::invalid_argument(name(i) + ": planner settings " + settings_phrase(s.settings) + " differ from " +
                                  name(0) + "'s " + settings_phrase(ref.settings));
    if (!(s.redraw == ref.redraw))
      throw std::invalid_argument(name(i) + ": noise " + redraw_phrase(s.redraw) + " differs from " + name(0) + "'s " +
                                  redraw_phrase(ref.redraw));
    if (s.planners != ref.planners)
      throw std::invalid_argument(name(i) + ": planners " + join(s.planners, ",") + " differ from " + name(0) + "'s " +
                                  join(ref.planners, ","));
  }
  const std::size_t P = ref.planners.size();
  std::vector<int> owner(static_cast<std::size_t>(ref.trials) * P, -1);
  std::vector<const TrialResult*> slot(owner.size(), nullptr);
  for (std::size_t i = 0; i < shards.size(); ++i) {
    for (const auto& t : shards[i].detail) {
      const int p = planner_index(ref.planners, t.planner);
      if (t.trial < 0 || t.trial >= ref.trials || p < 0)
        throw std::invalid_argument(name(i) + ": trial " + std::to_string(t.trial) + " (" + t.planner +
                                    ") is outside the evaluation");
      if (t.seed != ref.seed + static_cast<std::uint64_t>(t.trial))
        throw std::invalid_argument(name(i) + ": trial " + std::to_string(t.trial) + " ran on seed " +
                                    std::to_string(t.seed) + ", expected seed + trial = " +
                                    std::to_string(ref.seed + static_cast<std::uint64_t>(t.trial)));
      const std::size_t k = static_cast<std::size_t>(t.trial) * P + static_cast<std::size_t>(p);
      if (owner[k] >= 0)
        throw std::invalid_argument("trial " + std::to_string(t.trial) + " (" + t.planner + ") appears in both " +
                                    name(static_cast<std::size_t>(owner[k])) + " and " + name(i) +
                                    " (overlapping shards?)");
      owner[k] = static_cast<int>(i);
      slot[k] = &t;
    }
  }
  std::vector<int> missing;
  for (int trial = 0; trial < ref.trials; ++trial)
    for (std::size_t p = 0; p < P; ++p)
      if (owner[static_cast<std::size_t>(trial) * P + p] < 0) {
        missing.push_back(trial);
        break;
      }
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < std::min<std::size_t>(missing.size(), 5); ++i) list += (i ? ", " : "") + std::to_string(missing[i]);
    if (missing.size() > 5) list += " and " + std::to_string(missing.size() - 5) + " more";
    throw std::invalid_argument(std::to_string(missing.size()) + " of " + std::to_string(ref.trials) +
                                " trials are in no shard (" + list + "): is a shard file missing?");
  }
  EvalResult m = ref;
  m.shard_index = 0;
  m.shard_count = 1;
  m.interrupted = false;
  m.detail.clear();
  for (const TrialResult* t : slot) m.detail.push_back(*t);
  m.jobs = 0;
  m.wall_seconds = 0.0;
  for (const auto& s : shards) {
    m.jobs = std::max(m.jobs, s.jobs);
    m.wall_seconds += s.wall_seconds;
  }
  m.merged_from.clear();
  for (std::size_t i = 0; i < shards.size(); ++i) m.merged_from.push_back(name(i));
  return m;
}

}  // namespace eval
}  // namespace bc
