#pragma once
// What-if branches (docs/commands.md, `balloon replay LOG --from K`; play's step-back key, docs/keys.md):
// an episode re-simulated from its start to tick K exactly as it went, checked tick by tick against
// the records it went through, so that another planner or a person can take over at K from the very
// world the episode had there.
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/recorder.hpp"
#include "app/sim/episode.hpp"
#include "planning/planners/planner_settings.hpp"

namespace bc {

// The re-simulation differs from the record it checks: `SOURCE:LINE: tick J: FIELD: ...`.
struct ReproductionError : std::runtime_error {
  ReproductionError(const std::string& message, int tick_number, const std::string& field_name)
      : std::runtime_error(message), tick(tick_number), field(field_name) {}
  int tick = 0;       // the first tick that differs (-1: the header)
  std::string field;  // the log's key, e.g. `balloon[2]`, `contacts.base_wall`, `phi_true`
};

struct Resimulated {
  std::unique_ptr<Episode> episode;  // at state K, its planner the one that ran tick K-1 (or takeover)
  std::vector<TickRecord> records;   // the re-simulated records of ticks 0..K-1
};

// Re-simulates `history` (its header's seed and planner, `settings`, its play events' planner
// switches, each record's planner and, for manual ticks, its command) through ticks 0..K-1 in
// `scene`, and checks that every record t < K equals history.records[t] and that the state at K
// equals history.records[K] (when there is one), timing (tick_ms) aside. Then, when `takeover`
// names a planner other than the one running, switches to it at K. `source` and the record lines
// name the place in messages. Throws ReproductionError at the first difference, and
// std::invalid_argument for a planner name that is not in the registry.
// Requires 0 <= K <= the number of records.
Resimulated resimulate(const Scene& scene, const Recording& history, int K, const std::string& takeover,
                       const PlannerSettings& settings, bool measure_time, const std::string& source);

// The header's planner settings (`{"solver.iterations":7}`) as the overrides they were given as;
// a problem (not a number, unknown name, out of range) as one line, else nothing.
std::optional<std::string> overrides_from_json(const std::string& json, std::vector<SettingOverride>& out);

}  // namespace bc
