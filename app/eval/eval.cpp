#include "app/eval/eval.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/eval/eval_files.hpp"
#include "app/eval/paper_table.hpp"
#include "app/eval/plot.hpp"
#include "app/eval/stats.hpp"
#include "app/sim/episode.hpp"
#include "app/sim/planner_overrides.hpp"
#include "app/text.hpp"
#include "engine/scene_loader.hpp"
#include "planning/planners/planner.hpp"

namespace bc {
namespace eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxTrials = 10'000'000;

std::string pct(double v) { return std::isfinite(v) ? cell("%.1f%%", 100.0 * v) : "-"; }

// Shortest text that reads back to the same double (C++17 to_chars).
std::string exact(double v) {
  if (!std::isfinite(v)) return "";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

// The overrides in name order, as text: two shards run with the same --set items in any order match.
std::string sorted_text(std::vector<SettingOverride> v) {
  std::sort(v.begin(), v.end(), [](const SettingOverride& a, const SettingOverride& b) { return a.name < b.name; });
  return overrides_text(v);
}

// For a message: "'solver.iterations=7'", or "(the defaults)".
std::string settings_phrase(const std::vector<SettingOverride>& v) {
  return v.empty() ? "(the defaults)" : "'" + overrides_text(v) + "'";
}

int planner_index(const std::vector<std::string>& planners, const std::string& name) {
  const auto it = std::find(planners.begin(), planners.end(), name);
  return it == planners.end() ? -1 : static_cast<int>(it - planners.begin());
}

TrialResult run_one(const Scene& scene, int trial, std::uint64_t seed, const std::string& planner,
                    const PlannerSettings& settings) {
  EpisodeOptions eo;
  eo.planner = planner;
  eo.seed = seed;
  eo.planner_settings = settings;
  eo.keep_particles = false;  // nobody draws them here; copying 100s of points per tick is waste
  eo.measure_time = true;
  const auto t0 = std::chrono::steady_clock::now();
  const EpisodeSummary s = run_episode(scene, eo);
  const auto t1 = std::chrono::steady_clock::now();
  TrialResult r;
  r.trial = trial;
  r.seed = seed;
  r.planner = planner;
  r.eps = s.epsilon;
  r.success = s.success;
  r.caught_at = s.caught_at;
  r.contacts = s.contacts;
  r.nees_mean = s.nees_mean;
  r.observations_rejected = s.observations_rejected;
  r.tick_ms_median = s.tick_ms_median;
  r.tick_ms_p99 = s.tick_ms_p99;
  r.episode_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  return r;
}

void draw_progress(std::ostream& os, int done, int total, double elapsed_s, bool stopping) {
  constexpr int kWidth = 30;
  const double frac = total > 0 ? static_cast<double>(done) / total : 1.0;
  const int filled = static_cast<int>(std::floor(frac * kWidth));
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : kNaN;
  char buf[200];
  std::snprintf(buf, sizeof buf, "\reval [%s%s] %3d%%  %d/%d episodes  %.1f ep/s  %s %s%s",
                std::string(static_cast<std::size_t>(filled), '#').c_str(),
                std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(),
                static_cast<int>(std::floor(100.0 * frac)), done, total, rate,
                done >= total ? "elapsed" : "ETA", done >= total ? duration_text(elapsed_s).c_str() : duration_text(eta).c_str(),
                stopping ? "  (stopping: finishing the episodes in flight)" : "          ");
  os << buf << std::flush;
}

}  // namespace

std::optional<std::string> parse_shard(const std::string& text, int& index, int& count) {
  const auto slash = text.find('/');
  const std::string bad = "--shard: '" + text + "' is not I/N with 0 <= I < N (e.g. 0/4)";
  if (slash == std::string::npos) return bad;
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  auto number = [](const std::string& s, int& out) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    out = std::stoi(s);
    return true;
  };
  int i = 0, n = 0;
  if (!number(a, i) || !number(b, n) || n < 1 || i >= n) return bad;
  index = i;
  count = n;
  return std::nullopt;
}

std::optional<std::string> parse_planner_list(const std::string& text, std::vector<std::string>& planners) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string name;
  const auto& known = planner_names();
  while (std::getline(ss, name, ',')) {
    if (std::find(known.begin(), known.end(), name) == known.end())
      return "--planners: unknown planner '" + name + "' (expected a comma-separated list of: " + join(known) + ")";
    if (std::find(out.begin(), out.end(), name) != out.end()) return "--planners: '" + name + "' is given twice";
    out.push_back(name);
  }
  if (out.empty() || (!text.empty() && text.back() == ','))
    return "--planners: empty name in '" + text + "' (expected a comma-separated list of: " + join(known) + ")";
  planners = out;
  return std::nullopt;
}

std::vector<int> shard_trials(int trials, int index, int count) {
  std::vector<int> v;
  if (count < 1 || index < 0 || index >= count) return v;
  for (int i = index; i < trials; i += count) v.push_back(i);
  return v;
}

int EvalResult::trials_completed() const {
  std::set<int> t;
  for (const auto& r : detail) t.insert(r.trial);
  return static_cast<int>(t.size());
}

PlannerStats aggregate(const std::string& planner, const std::vector<TrialResult>& trials, double dt) {
  PlannerStats s;
  s.planner = planner;
  s.episodes = static_cast<int>(trials.size());
  std::vector<double> eps, reach_t, coll, nees, rej, tmed, tp99, ep_ms;
  for (const auto& t : trials) {
    eps.push_back(t.eps);
    if (t.success) ++s.successes;
    if (t.caught_at) reach_t.push_back(*t.caught_at * dt);
    coll.push_back(t.contacts.base_collisions());
    if (t.nees_mean) nees.push_back(*t.nees_mean);
    rej.push_back(t.observations_rejected);
    tmed.push_back(t.tick_ms_median);
    tp99.push_back(t.tick_ms_p99);
    ep_ms.push_back(t.episode_ms);
  }
  const double n = static_cast<double>(s.episodes);
  s.success_rate = s.episodes > 0 ? s.successes / n : kNaN;
  s.success_ci95 = s.episodes > 0 ? wilson_interval(s.successes, s.episodes) : std::pair<double, double>{kNaN, kNaN};
  s.eps_mean = mean(eps);
  s.eps_std = stddev(eps);
  s.eps_median = median(eps);
  s.reach_rate = s.episodes > 0 ? static_cast<double>(reach_t.size()) / n : kNaN;
  s.reach_time_median = median(reach_t);
  s.collisions_mean = mean(coll);
  s.nees_mean = mean(nees);
  s.nees_median = median(nees);
  s.rejected_mean = mean(rej);
  s.tick_ms_median = median(tmed);
  s.tick_ms_p99 = percentile(tp99, 0.99);
  const double m = mean(ep_ms);
  s.episodes_per_second = m > 0 ? 1000.0 / m : kNaN;
  return s;
}

std::vector<PlannerStats> planner_stats(const EvalResult& r) {
  std::vector<PlannerStats> out;
  for (const auto& p : r.planners) {
    std::vector<TrialResult> mine;
    for (const auto& t : r.detail)
      if (t.planner == p) mine.push_back(t);
    out.push_back(aggregate(p, mine, r.dt));
  }
  return out;
}

McNemarResult mcnemar(const EvalResult& r, const std::string& a, const std::string& b) {
  McNemarResult m;
  m.a = a;
  m.b = b;
  std::map<int, bool> sa, sb;
  for (const auto& t : r.detail) {
    if (t.planner == a) sa[t.trial] = t.success;
    if (t.planner == b) sb[t.trial] = t.success;
  }
  for (const auto& [trial, ok_a] : sa) {
    const auto it = sb.find(trial);
    if (it == sb.end()) continue;
    const bool ok_b = it->second;
    if (ok_a && ok_b) ++m.both;
    else if (ok_a) ++m.a_only;
    else if (ok_b) ++m.b_only;
    else ++m.neither;
  }
  m.p_value = mcnemar_exact_p(m.a_only, m.b_only);
  return m;
}

std::vector<McNemarResult> mcnemar_pairs(const EvalResult& r) {
  std::vector<McNemarResult> out;
  const bool has_naive = planner_index(r.planners, "naive") >= 0;
  if (has_naive)
    for (const auto& p : r.planners)
      if (p != "naive") out.push_back(mcnemar(r, p, "naive"));
  if (planner_index(r.planners, "ekf-pf") >= 0 && planner_index(r.planners, "oracle") >= 0)
    out.push_back(mcnemar(r, "ekf-pf", "oracle"));
  return out;
}

double episodes_per_second(const EvalResult& r) {
  return r.wall_seconds > 0 ? static_cast<double>(r.detail.size()) / r.wall_seconds : kNaN;
}

EvalResult run_evaluation(const Scene& scene, const EvalOptions& o, std::ostream* progress) {
  EvalResult r;
  r.scene = scene.name;
  r.scene_file = scene.source;
  r.scene_yaml = scene_to_yaml(scene);
  r.dt = scene.dt;
  r.ticks = scene.ticks();
  r.catch_radius = scene.catch_radius;
  r.seed = o.seed;
  r.trials = o.trials;
  r.planners = o.planners;
  r.settings = o.settings;
  const PlannerSettings settings = planner_settings(o.settings);
  r.shard_index = o.shard_index;
  r.shard_count = o.shard_count;

  const std::vector<int> trials = shard_trials(o.trials, o.shard_index, o.shard_count);
  const std::size_t P = o.planners.size();
  const std::size_t total = trials.size() * P;
  // Item k = (trials[k / P], planners[k % P]): trial-major, so that the items done when a stop
  // arrives are a prefix and all but the last few trials have every planner.
  std::vector<TrialResult> results(total);
  unsigned hw = std::thread::hardware_concurrency();
  int jobs = o.jobs > 0 ? o.jobs : static_cast<int>(hw > 0 ? hw : 1);
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(total, 1))));
  r.jobs = jobs;

  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::condition_variable cv;
  std::exception_ptr error;
  int done = 0, running = jobs;
  auto stopped = [&] { return o.stop != nullptr && o.stop->load(); };

  auto worker = [&] {
    for (;;) {
      // Every index fetched is run to the end, so the finished items are exactly [0, next).
      if (failed.load() || stopped()) break;
      const std::size_t k = next.fetch_add(1);
      if (k >= total) break;
      const int trial = trials[k / P];
      try {
        results[k] = run_one(scene, trial, o.seed + static_cast<std::uint64_t>(trial), o.planners[k % P], settings);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
        break;
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (o.on_episode) o.on_episode(done, static_cast<int>(total));
      cv.notify_all();
    }
    std::lock_guard<std::mutex> lock(mutex);
    --running;
    cv.notify_all();
  };

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(jobs));
  for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
  {
    std::unique_lock<std::mutex> lock(mutex);
    auto last_draw = t0 - std::chrono::seconds(1);
    while (running > 0) {
      cv.wait_for(lock, std::chrono::milliseconds(200));
      const auto now = std::chrono::steady_clock::now();
      if (progress && now - last_draw >= std::chrono::milliseconds(200)) {
        draw_progress(*progress, done, static_cast<int>(total), std::chrono::duration<double>(now - t0).count(),
                      stopped());
        last_draw = now;
      }
    }
  }
  for (auto& t : pool) t.join();
  const auto t1 = std::chrono::steady_clock::now();
  r.wall_seconds = std::chrono::duration<double>(t1 - t0).count();
  if (progress) {
    draw_progress(*progress, done, static_cast<int>(total), r.wall_seconds, false);
    *progress << "\n" << std::flush;
  }
  if (error) std::rethrow_exception(error);

  const std::size_t finished = std::min(next.load(), total);
  const std::size_t complete_trials = finished / P;
  r.interrupted = complete_trials < trials.size();
  results.resize(complete_trials * P);
  r.detail = std::move(results);
  return r;
}

// ---- JSON -------------------------------------------------------------------------------------

namespace {

using ojson = nlohmann::ordered_json;

// NaN (undefined) becomes null; nlohmann would do so too, but say it here.
ojson num(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

ojson contacts_json(const ContactCounts& c) {
  return ojson{{"base_obstacle", c.base_obstacle}, {"base_wall", c.base_wall},
               {"base_balloon", c.base_balloon},   {"link_balloon", c.link_balloon},
               {"balloon_obstacle", c.balloon_obstacle}, {"balloon_wall", c.balloon_wall}};
}

ojson stats_json(const PlannerStats& s) {
  return ojson{{"episodes", s.episodes},
               {"successes", s.successes},
               {"success_rate", num(s.success_rate)},
               {"success_ci95", ojson::array({num(s.success_ci95.first), num(s.success_ci95.second)})},
               {"eps_mean", num(s.eps_mean)},
               {"eps_std", num(s.eps_std)},
               {"eps_median", num(s.eps_median)},
               {"reach_rate", num(s.reach_rate)},
               {"reach_time_median", num(s.reach_time_median)},
               {"collisions_mean", num(s.collisions_mean)},
               {"nees_mean", num(s.nees_mean)},
               {"nees_median", num(s.nees_median)},
               {"observations_rejected_mean", num(s.rejected_mean)},
               {"tick_ms_median", num(s.tick_ms_median)},
               {"tick_ms_p99", num(s.tick_ms_p99)},
               {"episodes_per_second", num(s.episodes_per_second)}};
}

// A field reader that names the field in its one-line error.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw std::runtime_error(source_ + ": " + field + ": " + what);
  }
  const nlohmann::json& at(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object()) fail(path, "expected an object");
    const auto it = j.find(key);
    if (it == j.end()) fail(path.empty() ? key : path + "." + key, "missing (not an evaluation JSON of docs/eval-format.md?)");
    return *it;
  }
  std::string str(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    const auto& v = at(j, key, path);
    if (!v.is_string()) fail(name(key, path), "expected a string");
    return v.get<std::string>();
  }
  double number(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    const auto& v = at(j, key, path);
    if (!v.is_number()) fail(name(key, path), "expected a number");
    return v.get<double>();
  }
  std::optional<double> opt_number(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    const auto& v = at(j, key, path);
    if (v.is_null()) return std::nullopt;
    if (!v.is_number()) fail(name(key, path), "expected a number or null");
    return v.get<double>();
  }
  long long integer(const nlohmann::json& j, const std::string& key, const std::string& path, long long lo,
                    long long hi) const {
    const auto& v = at(j, key, path);
    if (!v.is_number_integer()) fail(name(key, path), "expected a whole number");
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
      fail(name(key, path), "out of range");
    const long long x = v.is_number_unsigned() ? static_cast<long long>(v.get<std::uint64_t>()) : v.get<long long>();
    if (x < lo || x > hi) fail(name(key, path), "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
  }
  std::uint64_t u64(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    const auto& v = at(j, key, path);
    if (!v.is_number_unsigned()) fail(name(key, path), "expected a whole number >= 0");
    return v.get<std::uint64_t>();
  }
  bool boolean(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    const auto& v = at(j, key, path);
    if (!v.is_boolean()) fail(name(key, path), "expected true or false");
    return v.get<bool>();
  }
  static std::string name(const std::string& key, const std::string& path) { return path.empty() ? key : path + "." + key; }

 private:
  std::string source_;
};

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
  ojson planners = ojson::object();
  for (const auto& s : planner_stats(r)) planners[s.planner] = stats_json(s);
  j["planners"] = planners;
  ojson mc = ojson::array();
  for (const auto& m : mcnemar_pairs(r))
    mc.push_back(ojson{{"a", m.a}, {"b", m.b}, {"a_only", m.a_only}, {"b_only", m.b_only}, {"both", m.both},
                       {"neither", m.neither}, {"p_value", num(m.p_value)}});
  j["mcnemar"] = mc;
  j["episodes"] = r.detail.size();
  j["jobs"] = r.jobs;
  j["wall_seconds"] = num(r.wall_seconds);
  j["episodes_per_second"] = num(episodes_per_second(r));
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
                           {"nees_mean", t.nees_mean ? num(*t.nees_mean) : ojson(nullptr)},
                           {"observations_rejected", t.observations_rejected},
                           {"tick_ms_median", num(t.tick_ms_median)},
                           {"tick_ms_p99", num(t.tick_ms_p99)},
                           {"episode_ms", num(t.episode_ms)},
                           {"contacts", contacts_json(t.contacts)}});
  }
  j["trials_detail"] = detail;
  j["scene_yaml"] = r.scene_yaml;
  return j.dump(1) + "\n";
}

EvalResult parse_result(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(source + ": not valid JSON: " + one_line(e.what()));
  }
  const Reader rd(source);
  if (!j.is_object()) rd.fail("(top level)", "expected an object (not an evaluation JSON of docs/eval-format.md?)");
  if (rd.str(j, "format", "") != "balloon-eval") rd.fail("format", "expected \"balloon-eval\"");
  if (rd.integer(j, "version", "", 1, 1) != 1) rd.fail("version", "expected 1");
  EvalResult r;
  r.scene = rd.str(j, "scene", "");
  r.scene_file = rd.str(j, "scene_file", "");
  r.scene_yaml = rd.str(j, "scene_yaml", "");
  r.dt = rd.number(j, "dt", "");
  r.ticks = static_cast<int>(rd.integer(j, "ticks", "", 0, std::numeric_limits<int>::max()));
  r.catch_radius = rd.number(j, "catch_radius", "");
  r.seed = rd.u64(j, "seed", "");
  r.trials = static_cast<int>(rd.integer(j, "trials", "", 1, kMaxTrials));
  r.interrupted = rd.boolean(j, "interrupted", "");
  const auto& shard = rd.at(j, "shard", "");
  r.shard_count = static_cast<int>(rd.integer(shard, "count", "shard", 1, kMaxTrials));
  r.shard_index = static_cast<int>(rd.integer(shard, "index", "shard", 0, r.shard_count - 1));
  const auto& order = rd.at(j, "planner_order", "");
  if (!order.is_array() || order.empty()) rd.fail("planner_order", "expected a non-empty list of names");
  for (const auto& p : order) {
    if (!p.is_string()) rd.fail("planner_order", "expected a list of names");
    r.planners.push_back(p.get<std::string>());
  }
  if (j.contains("settings")) {
    const auto& settings = j["settings"];
    if (!settings.is_object()) rd.fail("settings", "expected an object of setting names and numbers");
    for (const auto& item : settings.items()) {
      if (!item.value().is_number()) rd.fail("settings." + item.key(), "expected a number");
      r.settings.push_back({item.key(), item.value().get<double>()});
    }
    if (const auto p = overrides_problem(r.settings)) rd.fail("settings", *p);
  }
  r.jobs = static_cast<int>(rd.integer(j, "jobs", "", 0, 1 << 20));
  r.wall_seconds = rd.opt_number(j, "wall_seconds", "").value_or(0.0);
  if (j.contains("merged_from") && j["merged_from"].is_array())
    for (const auto& m : j["merged_from"])
      if (m.is_string()) r.merged_from.push_back(m.get<std::string>());
  const auto& detail = rd.at(j, "trials_detail", "");
  if (!detail.is_array()) rd.fail("trials_detail", "expected a list");
  for (std::size_t i = 0; i < detail.size(); ++i) {
    const auto& d = detail[i];
    const std::string path = "trials_detail[" + std::to_string(i) + "]";
    TrialResult t;
    t.trial = static_cast<int>(rd.integer(d, "trial", path, 0, r.trials - 1));
    t.seed = rd.u64(d, "seed", path);
    t.planner = rd.str(d, "planner", path);
    if (planner_index(r.planners, t.planner) < 0) rd.fail(path + ".planner", "'" + t.planner + "' is not in planner_order");
    t.eps = rd.number(d, "eps", path);
    t.success = rd.boolean(d, "success", path);
    const auto& ca = rd.at(d, "caught_at", path);
    if (!ca.is_null()) t.caught_at = static_cast<int>(rd.integer(d, "caught_at", path, 0, r.ticks));
    t.nees_mean = rd.opt_number(d, "nees_mean", path);
    t.observations_rejected = static_cast<int>(rd.integer(d, "observations_rejected", path, 0, std::numeric_limits<int>::max()));
    t.tick_ms_median = rd.opt_number(d, "tick_ms_median", path).value_or(kNaN);
    t.tick_ms_p99 = rd.opt_number(d, "tick_ms_p99", path).value_or(kNaN);
    t.episode_ms = rd.opt_number(d, "episode_ms", path).value_or(kNaN);
    const auto& c = rd.at(d, "contacts", path);
    const std::string cp = path + ".contacts";
    constexpr long long kMax = std::numeric_limits<int>::max();
    t.contacts.base_obstacle = static_cast<int>(rd.integer(c, "base_obstacle", cp, 0, kMax));
    t.contacts.base_wall = static_cast<int>(rd.integer(c, "base_wall", cp, 0, kMax));
    t.contacts.base_balloon = static_cast<int>(rd.integer(c, "base_balloon", cp, 0, kMax));
    t.contacts.link_balloon = static_cast<int>(rd.integer(c, "link_balloon", cp, 0, kMax));
    t.contacts.balloon_obstacle = static_cast<int>(rd.integer(c, "balloon_obstacle", cp, 0, kMax));
    t.contacts.balloon_wall = static_cast<int>(rd.integer(c, "balloon_wall", cp, 0, kMax));
    r.detail.push_back(t);
  }
  return r;
}

// ---- CSV and the table --------------------------------------------------------------------------

std::string csv_text(const EvalResult& r) {
  std::ostringstream os;
  os << "trial,seed,planner,eps,success,caught_at,reach_time_s,collisions,base_obstacle,base_wall,base_balloon,"
        "link_balloon,balloon_obstacle,balloon_wall,nees_mean,observations_rejected,tick_ms_median,tick_ms_p99,"
        "episode_ms\n";
  for (const auto& t : r.detail) {
    const auto& c = t.contacts;
    os << t.trial << ',' << t.seed << ',' << t.planner << ',' << exact(t.eps) << ',' << (t.success ? 1 : 0) << ','
       << (t.caught_at ? std::to_string(*t.caught_at) : "") << ','
       << (t.caught_at ? exact(*t.caught_at * r.dt) : "") << ',' << c.base_collisions() << ',' << c.base_obstacle << ','
       << c.base_wall << ',' << c.base_balloon << ',' << c.link_balloon << ',' << c.balloon_obstacle << ','
       << c.balloon_wall << ',' << (t.nees_mean ? exact(*t.nees_mean) : "") << ',' << t.observations_rejected << ','
       << exact(t.tick_ms_median) << ',' << exact(t.tick_ms_p99) << ',' << exact(t.episode_ms) << '\n';
  }
  return os.str();
}

std::string table_text(const EvalResult& r) {
  std::ostringstream os;
  const int done = r.trials_completed();
  os << "scene " << r.scene;
  if (!r.scene_file.empty()) os << " (" << r.scene_file << ")";
  os << ": T = " << r.ticks << " ticks of " << cell("%g", r.dt) << " s, catch radius " << cell("%g", r.catch_radius)
     << " m\n";
  os << r.trials << " trials, trial i on seed " << r.seed << " + i, every planner on the same seeds";
  if (r.shard_count > 1)
    os << "; shard " << r.shard_index << "/" << r.shard_count << " (trials i with i % " << r.shard_count
       << " == " << r.shard_index << "): " << done << " trials";
  if (!r.merged_from.empty()) os << "; merged from " << r.merged_from.size() << " shards";
  os << "\n";
  if (!r.settings.empty()) os << settings_note(r.settings) << "\n";
  if (r.interrupted) os << "INTERRUPTED: " << done << " trials completed; the numbers below are theirs\n";
  os << "\n";

  const auto stats = planner_stats(r);
  std::size_t w = 7;
  for (const auto& s : stats) w = std::max(w, s.planner.size());
  char line[400];
  std::snprintf(line, sizeof line, "%-*s %5s  %-16s %6s  %-22s %6s %8s %6s %6s  %-15s %7s\n", static_cast<int>(w),
                "planner", "n", "eps mean +- std", "median", "success [95% Wilson]", "reach", "t_reach", "coll.",
                "NEES", "tick ms med/p99", "ep/s");
  os << line;
  for (const auto& s : stats) {
    const std::string eps = cell("%.3f", s.eps_mean) + " +- " + cell("%.3f", s.eps_std) + " m";
    const std::string succ = cell("%5.1f%%", 100.0 * s.success_rate) + " [" + cell("%.1f", 100.0 * s.success_ci95.first) +
                             ", " + cell("%.1f", 100.0 * s.success_ci95.second) + "]";
    const std::string reach_t = std::isfinite(s.reach_time_median) ? cell("%.2f s", s.reach_time_median) : "-";
    const std::string tick = cell("%.2f", s.tick_ms_median) + " / " + cell("%.2f", s.tick_ms_p99);
    std::snprintf(line, sizeof line, "%-*s %5d  %-16s %6s  %-22s %6s %8s %6s %6s  %-15s %7s\n", static_cast<int>(w),
                  s.planner.c_str(), s.episodes, eps.c_str(), cell("%.3f", s.eps_median).c_str(), succ.c_str(),
                  pct(s.reach_rate).c_str(), reach_t.c_str(), cell("%.2f", s.collisions_mean).c_str(),
                  cell("%.2f", s.nees_mean).c_str(), tick.c_str(), cell("%.1f", s.episodes_per_second).c_str());
    os << line;
  }
  os << "\n";
  os << "eps: final distance d(T) of the end effector to the balloon; success: eps <= " << cell("%g", r.catch_radius)
     << " m; reach: ever within it (t_reach: median first time)\n"
        "coll.: base-obstacle + base-wall contacts per episode; NEES: the EKF's mean NEES against the truth "
        "(4 for a consistent filter)\n"
        "tick ms: median of the episodes' median / 99th percentile of the episodes' p99 planning time; "
        "ep/s: episodes per second of one thread\n";

  const auto mc = mcnemar_pairs(r);
  if (!mc.empty()) {
    os << "\nMcNemar's exact test on success, paired by trial (two-sided):\n";
    std::size_t wp = 0;
    for (const auto& m : mc) wp = std::max(wp, m.a.size() + m.b.size() + 4);
    for (const auto& m : mc) {
      const std::string pair = m.a + " vs " + m.b;
      const std::string p = p_value_text(m.p_value);
      std::snprintf(line, sizeof line, "  %-*s  only %s succeeded: %4d, only %s: %4d, both: %4d, neither: %4d   p = %s\n",
                    static_cast<int>(wp), pair.c_str(), m.a.c_str(), m.a_only, m.b.c_str(), m.b_only, m.both, m.neither,
                    p.c_str());
      os << line;
    }
  }
  const double eps_rate = episodes_per_second(r);
  os << "\n" << r.detail.size() << " episodes in " << cell("%.1f", r.wall_seconds) << " s";
  if (r.merged_from.empty()) os << " on " << r.jobs << (r.jobs == 1 ? " thread" : " threads");
  else os << " (sum over the shards)";
  os << ": " << cell("%.1f", eps_rate) << " episodes/s (wall-clock timings vary from run to run)\n";
  return os.str();
}

// ---- merge --------------------------------------------------------------------------------------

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

// ---- the commands -------------------------------------------------------------------------------

namespace {

constexpr int kOk = 0, kFailure = 1, kBadInput = 2, kInterrupted = 130;

struct Output {
  std::string path;
  const char* what;
};

// Checks every output before any work: exit 2 material.
std::optional<std::string> outputs_problem(const std::vector<Output>& outs, bool force) {
  std::set<std::string> seen;
  for (const auto& o : outs) {
    if (o.path.empty()) continue;
    if (!seen.insert(o.path).second) return o.path + ": given for two outputs";
    if (std::string(o.what) == "plot" && !has_png_extension(o.path))
      return o.path + ": the plot must be a .png file";
    if (std::string(o.what) == "table" && !table_format_of(o.path))
      return o.path + ": the table must be a .md (Markdown) or .tex (LaTeX) file";
    if (auto p = output_problem(o.path, force)) return *p;
  }
  return std::nullopt;
}

// Writes each output whole or not at all; reports each on `err`. False if one failed.
bool write_outputs(const EvalResult& r, const std::string& json, const std::string& csv, const std::string& table,
                   const std::string& plot, std::ostream& err, const std::string& who) {
  bool ok = true;
  auto text_out = [&](const std::string& path, const std::string& text) {
    if (path.empty()) return;
    if (write_text_atomically(path, text)) {
      err << "wrote " << path << "\n";
    } else {
      err << who << ": cannot write " << path << "\n";
      ok = false;
    }
  };
  text_out(json, to_json_text(r));
  text_out(csv, csv_text(r));
  if (!table.empty()) text_out(table, paper_table_text(r, *table_format_of(table)));
  if (!plot.empty()) {
    if (write_plot(r, plot)) {
      err << "wrote " << plot << "\n";
    } else {
      err << who << ": cannot write " << plot << "\n";
      ok = false;
    }
  }
  return ok;
}

}  // namespace
}  // namespace eval

int eval_command(const EvalOptions& o, std::ostream& out, std::ostream& err) {
  using namespace eval;
  const std::string who = "balloon eval";
  // ---- bad input, all of it before any episode runs --------------------------------------------
  if (o.trials < 1 || o.trials > kMaxTrials) {
    err << who << ": --trials: " << o.trials << " is not in [1, " << kMaxTrials << "]\n";
    return kBadInput;
  }
  if (o.jobs < 0) {
    err << who << ": --jobs: " << o.jobs << " is negative (0: one per core)\n";
    return kBadInput;
  }
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    err << who << ": --shard: " << o.shard_index << "/" << o.shard_count << " is not I/N with 0 <= I < N\n";
    return kBadInput;
  }
  if (o.planners.empty()) {
    err << who << ": --planners: none given (expected a comma-separated list of: " << join(planner_names()) << ")\n";
    return kBadInput;
  }
  {
    std::vector<std::string> checked;
    if (auto p = parse_planner_list(join(o.planners, ","), checked)) {
      err << who << ": " << *p << "\n";
      return kBadInput;
    }
  }
  Scene scene = o.scene;
  if (!o.scene_path.empty()) {
    try {
      scene = load_scene(o.scene_path);
    } catch (const SceneError& e) {
      err << one_line(e.what()) << "\n";
      return kBadInput;
    } catch (const std::exception& e) {
      err << who << ": " << o.scene_path << ": " << one_line(e.what()) << "\n";
      return kBadInput;
    }
  }
  if (auto p = outputs_problem(
          {{o.json_path, "json"}, {o.csv_path, "csv"}, {o.table_path, "table"}, {o.plot_path, "plot"}}, o.force)) {
    err << who << ": " << *p << "\n";
    return kBadInput;
  }

  if (const auto p = overrides_problem(o.settings)) {
    err << who << ": --set: " << *p << "\n";
    return kBadInput;
  }

  // ---- the run ---------------------------------------------------------------------------------
  EvalResult r;
  try {
    r = run_evaluation(scene, o, o.progress ? &err : nullptr);
  } catch (const std::exception& e) {
    err << who << ": an episode failed: " << one_line(e.what()) << "\n";
    return kFailure;
  }
  out << table_text(r) << std::flush;
  const bool ok = write_outputs(r, o.json_path, o.csv_path, o.table_path, o.plot_path, err, who);
  if (r.interrupted) {
    err << who << ": interrupted: " << r.trials_completed() << " of "
        << shard_trials(o.trials, o.shard_index, o.shard_count).size() << " trials completed"
        << (o.json_path.empty() ? "" : " (written with \"interrupted\": true)") << "\n";
    return kInterrupted;
  }
  return ok ? kOk : kFailure;
}

int eval_merge_command(const MergeOptions& o, std::ostream& out, std::ostream& err) {
  using namespace eval;
  const std::string who = "balloon eval merge";
  if (o.shard_paths.empty()) {
    err << who << ": no shard files given\n";
    return kBadInput;
  }
  if (auto p = outputs_problem(
          {{o.json_path, "json"}, {o.csv_path, "csv"}, {o.table_path, "table"}, {o.plot_path, "plot"}}, o.force)) {
    err << who << ": " << *p << "\n";
    return kBadInput;
  }
  std::vector<EvalResult> shards;
  for (const auto& path : o.shard_paths) {
    std::string text;
    if (!read_text_file(path, text)) {
      err << who << ": " << path << ": cannot read\n";
      return kBadInput;
    }
    try {
      shards.push_back(parse_result(text, path));
    } catch (const std::exception& e) {
      err << who << ": " << one_line(e.what()) << "\n";
      return kBadInput;
    }
  }
  EvalResult merged;
  try {
    merged = merge_results(shards, o.shard_paths);
  } catch (const std::exception& e) {
    err << who << ": " << one_line(e.what()) << "\n";
    return kBadInput;
  }
  out << table_text(merged) << std::flush;
  return write_outputs(merged, o.json_path, o.csv_path, o.table_path, o.plot_path, err, who) ? kOk : kFailure;
}

int eval_merge_command(const std::vector<std::string>& shard_paths, const std::string& json_path, bool force,
                       std::ostream& out, std::ostream& err) {
  MergeOptions m;
  m.shard_paths = shard_paths;
  m.json_path = json_path;
  m.force = force;
  return eval_merge_command(m, out, err);
}

}  // namespace bc
