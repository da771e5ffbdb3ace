#include "app/branch.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "app/io/json_writer.hpp"
#include "app/io/number_text.hpp"
#include "app/sim/planner_overrides.hpp"

namespace bc {
namespace {

using Json = nlohmann::ordered_json;

// The first place where `a` and `b` differ, as the log's field name (`balloon[2]`, `contacts.base_wall`),
// or empty when they are equal.
std::string first_difference(const Json& a, const Json& b, const std::string& path) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string key = path.empty() ? it.key() : path + "." + it.key();
      if (!b.contains(it.key())) return key;
      const std::string d = first_difference(it.value(), b.at(it.key()), key);
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it) {
      if (!a.contains(it.key())) return path.empty() ? it.key() : path + "." + it.key();
    }
    return "";
  }
  if (a.is_array() && b.is_array()) {
    if (a.size() != b.size()) return path;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string d = first_difference(a[i], b[i], path + "[" + std::to_string(i) + "]");
      if (!d.empty()) return d;
    }
    return "";
  }
  return a == b ? "" : path;
}

// The value at a field name of first_difference, as JSON text.
std::string value_at(const Json& j, const std::string& field) {
  const Json* at = &j;
  std::size_t i = 0;
  while (i < field.size() && at) {
    if (field[i] == '[') {
      const std::size_t end = field.find(']', i);
      const std::size_t k = std::stoul(field.substr(i + 1, end - i - 1));
      at = at->is_array() && k < at->size() ? &(*at)[k] : nullptr;
      i = end + 1;
    } else {
      if (field[i] == '.') ++i;
      const std::size_t end = std::min(field.find_first_of(".[", i), field.size());
      const std::string key = field.substr(i, end - i);
      at = at->is_object() && at->contains(key) ? &at->at(key) : nullptr;
      i = end;
    }
  }
  return at ? json_text(*at) : std::string("(none)");
}

std::string place(const std::string& source, const Recording& h, int tick) {
  std::string where = source.empty() ? "the episode" : source;
  if (tick >= 0 && static_cast<std::size_t>(tick) < h.record_lines.size()) {
    where += ":" + std::to_string(h.record_lines[static_cast<std::size_t>(tick)]);
  } else if (tick < 0 && !source.empty()) {
    where += ":1";
  }
  return where;
}

[[noreturn]] void differs(const std::string& source, const Recording& h, int tick, const std::string& field,
                          const std::string& logged, const std::string& resimulated) {
  throw ReproductionError(place(source, h, tick) + ": " + (tick >= 0 ? "tick " + std::to_string(tick) + ": " : "") +
                              field + ": the re-simulation gives " + resimulated + " where the log has " + logged +
                              " (the log was changed, or written by another scene, seed or build)",
                          tick, field);
}

// A record's line with its timing left out.
Json untimed(TickRecord r, bool particles) {
  r.tick_ms = 0.0;
  return Json::parse(tick_line(r, particles));
}

// The keys of a tick line that are the state, not the tick's belief or choice (for the state at K).
const char* const kStateKeys[] = {"tick", "t", "balloon", "robot", "ee", "distance", "caught", "contacts"};

void check_record(const std::string& source, const Recording& h, const TickRecord& logged, const TickRecord& now,
                  bool state_only) {
  Json a = untimed(logged, h.header.particles), b = untimed(now, h.header.particles);
  if (state_only) {
    Json sa = Json::object(), sb = Json::object();
    for (const char* k : kStateKeys) {
      sa[k] = a.at(k);
      sb[k] = b.at(k);
    }
    a = sa;
    b = sb;
  }
  if (a == b) return;
  const std::string field = first_difference(a, b, "");
  differs(source, h, logged.tick, field, value_at(a, field), value_at(b, field));
}

const std::string kPlannerAction = "planner ";

}  // namespace

Resimulated resimulate(const Scene& scene, const Recording& h, int K, const std::string& takeover,
                       const PlannerSettings& settings, bool measure_time, const std::string& source) {
  if (K < 0 || static_cast<std::size_t>(K) > h.records.size()) {
    throw std::invalid_argument("resimulate: tick " + std::to_string(K) + " outside the history's records");
  }
  EpisodeOptions eo;
  // From tick 0 the taking-over planner is the first: built as `run` builds it.
  eo.planner = K == 0 && !takeover.empty() ? takeover : h.header.planner;
  eo.seed = h.header.seed;
  eo.planner_settings = settings;
  eo.keep_particles = true;
  eo.measure_time = measure_time;
  Resimulated out;
  out.episode = std::make_unique<Episode>(scene, eo);
  Episode& e = *out.episode;
  const auto phi = [&](const char* field, double logged, double now) {
    if (!(logged == now)) differs(source, h, -1, field, number_text(logged), number_text(now));
  };
  phi("phi_told", h.header.phi_told, e.world().phi_told());
  phi("phi_true", h.header.phi_true, e.world().phi_true());
  out.records.reserve(static_cast<std::size_t>(K));
  std::size_t next_event = 0;
  for (int t = 0; t < K; ++t) {
    const TickRecord& logged = h.records[static_cast<std::size_t>(t)];
    // play's `p` at tick t: each press built its planner afresh (p x4 comes back to the same name, reset).
    for (; next_event < h.key_events.size() && h.key_events[next_event].tick <= t; ++next_event) {
      const KeyEvent& ev = h.key_events[next_event];
      if (ev.tick == t && ev.action.rfind(kPlannerAction, 0) == 0) e.set_planner(ev.action.substr(kPlannerAction.size()));
    }
    if (logged.planner != e.planner_name()) e.set_planner(logged.planner);
    const bool manual = logged.mode == "manual";
    const TickRecord& now = manual ? e.step(logged.control) : e.step();
    check_record(source, h, logged, now, false);
    out.records.push_back(now);
  }
  if (static_cast<std::size_t>(K) < h.records.size()) {
    check_record(source, h, h.records[static_cast<std::size_t>(K)], e.final_record(), true);
  }
  // At T there is nothing left to take over.
  if (!takeover.empty() && takeover != e.planner_name() && !e.done()) e.set_planner(takeover);
  return out;
}

std::optional<std::string> overrides_from_json(const std::string& text, std::vector<SettingOverride>& out) {
  const Json j = Json::parse(text, nullptr, false);
  if (!j.is_object()) return std::string("not a JSON object");
  std::vector<SettingOverride> o;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!it.value().is_number()) return it.key() + ": not a number";
    o.push_back({it.key(), it.value().get<double>()});
  }
  if (auto p = overrides_problem(o)) return p;
  out = o;
  return std::nullopt;
}

}  // namespace bc
