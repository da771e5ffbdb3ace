#include "app/eval/result_json.hpp"

#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "app/eval/stats.hpp"
#include "app/io/contacts_json.hpp"
#include "app/io/json_reader.hpp"
#include "app/io/json_writer.hpp"
#include "app/io/text.hpp"
#include "app/sim/planner_overrides.hpp"

namespace bc {
namespace eval {
namespace {

using ojson = nlohmann::ordered_json;

ojson stats_json(const PlannerStats& s) {
  return ojson{{"episodes", s.episodes},
               {"successes", s.successes},
               {"success_rate", json_number(s.success_rate)},
               {"success_ci95", ojson::array({json_number(s.success_ci95.first), json_number(s.success_ci95.second)})},
               {"eps_mean", json_number(s.eps_mean)},
               {"eps_std", json_number(s.eps_std)},
               {"eps_median", json_number(s.eps_median)},
               {"reach_rate", json_number(s.reach_rate)},
               {"reach_time_median", json_number(s.reach_time_median)},
               {"collisions_mean", json_number(s.collisions_mean)},
               {"nees_mean", json_number(s.nees_mean)},
               {"nees_median", json_number(s.nees_median)},
               {"observations_rejected_mean", json_number(s.rejected_mean)},
               {"tick_ms_median", json_number(s.tick_ms_median)},
               {"tick_ms_p99", json_number(s.tick_ms_p99)},
               {"episodes_per_second", json_number(s.episodes_per_second)}};
}

ojson calibration_json(const PlannerCalibration& c) {
  ojson ticks = ojson::array();
  for (std::size_t k = 0; k < c.at.size(); ++k) {
    const Calibration& a = c.at[k];
    ojson bins = ojson::array();
    for (std::size_t b = 0; b < a.bins.size(); ++b) {
      const double lo = static_cast<double>(b) / kCalibrationBins, hi = static_cast<double>(b + 1) / kCalibrationBins;
      bins.push_back(ojson{{"lo", json_number(lo)},
                           {"hi", json_number(hi)},
                           {"n", a.bins[b].n},
                           {"p_mean", json_number(a.bins[b].p_mean)},
                           {"success_rate", json_number(a.bins[b].success_rate)}});
    }
    ticks.push_back(ojson{{"name", kCalibrationTickNames[k]},
                          {"tick", c.ticks[k]},
                          {"n", a.n},
                          {"success_rate", json_number(a.success_rate)},
                          {"brier", json_number(a.brier)},
                          {"brier_constant", json_number(a.brier_constant)},
                          {"ece", json_number(a.ece)},
                          {"bins", bins}});
  }
  return ojson{{"bins", kCalibrationBins}, {"ticks", ticks}};
}

ojson p_catch_json(const TrialResult& t) {
  bool any = false;
  ojson a = ojson::array();
  for (const auto& p : t.p_catch) {
    any = any || p.has_value();
    a.push_back(p ? json_number(*p) : ojson(nullptr));
  }
  return any ? a : ojson(nullptr);
}

// The document's problems are one std::runtime_error line, `SOURCE: field: expected ...`.
class DocumentErrors final : public JsonErrors {
 public:
  explicit DocumentErrors(std::string source) : source_(std::move(source)) {}

 private:
  void throw_for(const JsonProblem& p) const override {
    throw std::runtime_error(source_ + ": " + p.field + ": " + text(p));
  }
  static std::string text(const JsonProblem& p) {
    switch (p.kind) {
      case JsonProblem::Kind::kMissing: return "missing (not an evaluation JSON of docs/eval-format.md?)";
      case JsonProblem::Kind::kUnknownKey: return "unknown key";
      case JsonProblem::Kind::kWrongType: return "expected " + p.expected;
      case JsonProblem::Kind::kOutOfRange:
        return p.range ? "out of range [" + std::to_string(p.range->first) + ", " + std::to_string(p.range->second) + "]"
                       : std::string("out of range");
      case JsonProblem::Kind::kInvalid: break;
    }
    return p.message;
  }
  std::string source_;
};

using In = JsonReader<nlohmann::json>;

int count(const In& in) { return static_cast<int>(in.integer(0, std::numeric_limits<int>::max())); }

TrialResult read_trial(const In& d, const EvalResult& r) {
  TrialResult t;
  t.trial = static_cast<int>(d.at("trial").integer(0, r.trials - 1));
  t.seed = d.at("seed").unsigned64();
  t.planner = d.at("planner").text();
  if (planner_index(r.planners, t.planner) < 0) d.fail(d.field("planner"), "'" + t.planner + "' is not in planner_order");
  t.eps = d.at("eps").number();
  t.success = d.at("success").boolean();
  if (const In caught_at = d.at("caught_at"); !caught_at.is_null()) {
    t.caught_at = static_cast<int>(caught_at.integer(0, r.ticks));
  }
  t.nees_mean = d.at("nees_mean").number_or_null();
  t.observations_rejected = count(d.at("observations_rejected"));
  // Optional: a JSON written before the predictor existed lacks it; null for a planner without one.
  if (d.has("p_catch")) {
    const In p = d.at("p_catch");
    if (!p.is_null()) {
      if (!p.value().is_array() || p.value().size() != t.p_catch.size())
        p.wrong_type("a list of " + std::to_string(t.p_catch.size()) + " probabilities (or nulls), or null");
      for (std::size_t k = 0; k < t.p_catch.size(); ++k) {
        const In v = p.item(k);
        if (v.is_null()) continue;
        const double x = v.number();
        if (!(x >= 0.0 && x <= 1.0)) v.fail(v.path(), "expected a probability in [0, 1] or null");
        t.p_catch[k] = x;
      }
    }
  }
  t.tick_ms_median = d.at("tick_ms_median").number_or_null().value_or(kNaN);
  t.tick_ms_p99 = d.at("tick_ms_p99").number_or_null().value_or(kNaN);
  t.episode_ms = d.at("episode_ms").number_or_null().value_or(kNaN);
  // Keys beside the six counts are passed over (a later version may add pairs).
  t.contacts = read_contact_counts(d.at("contacts"));
  return t;
}

}  // namespace

std::string to_json_text(const EvalResult& r) {
  ojson j;
  j["format"] = "balloon-eval";
  j["version"] = 1;
  j["scene"] = r.scene;
  j["scene_file"] = r.scene_file;
  j["dt"] = r.dt;
  j["ticks"] = r.ticks;
  j["catch_radius"] = r.catch_radius;
  j["seed"] = r.seed;
  j["trials"] = r.trials;
  j["trials_completed"] = r.trials_completed();
  j["interrupted"] = r.interrupted;
  j["shard"] = ojson{{"index", r.shard_index}, {"count", r.shard_count}};
  j["planner_order"] = r.planners;
  j["settings"] = ojson::parse(overrides_json(r.settings));
  if (r.redraw) j["redraw"] = ojson{{"tick", r.redraw->tick}, {"draw", r.redraw->draw}};
  ojson planners = ojson::object();
  for (const auto& s : planner_stats(r)) planners[s.planner] = stats_json(s);
  j["planners"] = planners;
  ojson mc = ojson::array();
  for (const auto& m : mcnemar_pairs(r))
    mc.push_back(ojson{{"a", m.a}, {"b", m.b}, {"a_only", m.a_only}, {"b_only", m.b_only}, {"both", m.both},
                       {"neither", m.neither}, {"p_value", json_number(m.p_value)}});
  j["mcnemar"] = mc;
  ojson cal = ojson::object();
  for (const auto& c : planner_calibration(r)) cal[c.planner] = calibration_json(c);
  j["calibration"] = cal;
  j["episodes"] = r.detail.size();
  j["jobs"] = r.jobs;
  j["wall_seconds"] = json_number(r.wall_seconds);
  j["episodes_per_second"] = json_number(episodes_per_second(r));
  if (!r.merged_from.empty()) j["merged_from"] = r.merged_from;
  ojson detail = ojson::array();
  for (const auto& t : r.detail) {
    detail.push_back(ojson{{"trial", t.trial},
                           {"seed", t.seed},
                           {"planner", t.planner},
                           {"eps", t.eps},
                           {"success", t.success},
                           {"caught_at", t.caught_at ? ojson(*t.caught_at) : ojson(nullptr)},
                           {"collisions", t.contacts.base_collisions()},
                           {"nees_mean", t.nees_mean ? json_number(*t.nees_mean) : ojson(nullptr)},
                           {"observations_rejected", t.observations_rejected},
                           {"p_catch", p_catch_json(t)},
                           {"tick_ms_median", json_number(t.tick_ms_median)},
                           {"tick_ms_p99", json_number(t.tick_ms_p99)},
                           {"episode_ms", json_number(t.episode_ms)},
                           {"contacts", contacts_json(t.contacts)}});
  }
  j["trials_detail"] = detail;
  j["scene_yaml"] = r.scene_yaml;
  return json_text(j, 1) + "\n";
}

EvalResult parse_result(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(source + ": not valid JSON: " + one_line(e.what()));
  }
  const DocumentErrors errors(source);
  const In in(j, errors);
  if (!j.is_object()) in.fail("(top level)", "expected an object (not an evaluation JSON of docs/eval-format.md?)");
  if (in.at("format").text() != "balloon-eval") in.fail("format", "expected \"balloon-eval\"");
  in.at("version").integer(1, 1);
  EvalResult r;
  r.scene = in.at("scene").text();
  r.scene_file = in.at("scene_file").text();
  r.scene_yaml = in.at("scene_yaml").text();
  r.dt = in.at("dt").number();
  r.ticks = static_cast<int>(in.at("ticks").integer(0, std::numeric_limits<int>::max()));
  r.catch_radius = in.at("catch_radius").number();
  r.seed = in.at("seed").unsigned64();
  r.trials = static_cast<int>(in.at("trials").integer(1, kMaxTrials));
  r.interrupted = in.at("interrupted").boolean();
  const In shard = in.at("shard");
  r.shard_count = static_cast<int>(shard.at("count").integer(1, kMaxTrials));
  r.shard_index = static_cast<int>(shard.at("index").integer(0, r.shard_count - 1));
  const nlohmann::json& order = in.at("planner_order").value();
  if (!order.is_array() || order.empty()) in.fail("planner_order", "expected a non-empty list of names");
  for (const auto& p : order) {
    if (!p.is_string()) in.fail("planner_order", "expected a list of names");
    r.planners.push_back(p.get<std::string>());
  }
  if (in.has("settings")) {
    const nlohmann::json& settings = in.at("settings").value();
    if (!settings.is_object()) in.fail("settings", "expected an object of setting names and numbers");
    // In name order: nlohmann::json keeps an object's keys sorted.
    for (const auto& item : settings.items()) {
      if (!item.value().is_number()) in.fail("settings." + item.key(), "expected a number");
      r.settings.push_back({item.key(), item.value().get<double>()});
    }
    if (const auto p = overrides_problem(r.settings)) in.fail("settings", *p);
  }
  if (in.has("redraw") && !in.at("redraw").value().is_null()) {
    const In redraw = in.at("redraw");
    NoiseRedraw d;
    d.tick = static_cast<int>(redraw.at("tick").integer(0, std::numeric_limits<int>::max()));
    if (d.tick >= r.ticks)
      in.fail("redraw.tick", "expected a tick within the scene's ticks 0.." + std::to_string(r.ticks - 1));
    d.draw = redraw.at("draw").unsigned64();
    if (d.draw == 0) in.fail("redraw.draw", "expected a draw of 1 or more (0 is the seeds' own noise)");
    r.redraw = d;
  }
  r.jobs = static_cast<int>(in.at("jobs").integer(0, 1 << 20));
  r.wall_seconds = in.at("wall_seconds").number_or_null().value_or(0.0);
  if (in.has("merged_from") && j["merged_from"].is_array())
    for (const auto& m : j["merged_from"])
      if (m.is_string()) r.merged_from.push_back(m.get<std::string>());
  const In detail = in.at("trials_detail");
  if (!detail.value().is_array()) in.fail("trials_detail", "expected a list");
  for (std::size_t i = 0; i < detail.value().size(); ++i) r.detail.push_back(read_trial(detail.item(i), r));
  return r;
}

}  // namespace eval
}  // namespace bc
