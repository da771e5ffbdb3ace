#include "app/recorder.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "app/text.hpp"
#include "engine/scene_loader.hpp"

#ifndef BC_VERSION
#define BC_VERSION "unknown"
#endif

namespace bc {

using Json = nlohmann::ordered_json;

const char* program_version() { return BC_VERSION; }

namespace {

// The header's and the scene's word for a differential base (robot.drive); a holonomic one, the
// default, is written without it.
constexpr const char* kDifferentialWord = "differential";

// dump() never throws: invalid UTF-8 in a string is replaced rather than rejected.
std::string dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

// Non-finite values become null (JSON has no NaN); nlohmann would do the same, but saying so here
// keeps the format's rule in one place.
Json num(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

template <typename V>
Json vec(const V& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(num(v[i]));
  return a;
}

Json points(const std::vector<Vec2>& ps) {
  Json a = Json::array();
  for (const Vec2& p : ps) a.push_back(vec(p));
  return a;
}

Json contacts_json(const ContactCounts& c) {
  return Json{{"base_obstacle", c.base_obstacle}, {"base_wall", c.base_wall},
              {"base_balloon", c.base_balloon},   {"link_balloon", c.link_balloon},
              {"balloon_obstacle", c.balloon_obstacle}, {"balloon_wall", c.balloon_wall}};
}

Json tick_faults_json(const TickFaults& f) {
  return Json{{"observation_rejected", f.observation_rejected}, {"covariance_repairs", f.covariance_repairs},
              {"solver_failed", f.solver_failed}, {"solver_converged", f.solver_converged}};
}

Json fault_counts_json(const FaultCounts& f) {
  return Json{{"observations_rejected", f.observations_rejected}, {"covariance_repairs", f.covariance_repairs},
              {"solver_failures", f.solver_failures}, {"solver_not_converged", f.solver_not_converged}};
}

// The scene's robot block. A differential base's keys (drive, heading, max_turn_accel) only for a
// differential base, where the scene's YAML has them, so that a holonomic robot's log is as before.
Json robot_json(const RobotParams& r) {
  const bool differential = r.drive == Drive::kDifferential;
  Json j = Json::object();
  if (differential) j["drive"] = kDifferentialWord;
  j["base"] = vec(r.base);
  if (differential) j["heading"] = num(r.heading);
  j["joints"] = vec(r.joints);
  j["base_radius"] = num(r.base_radius);
  j["links"] = vec(r.links);
  j["max_base_accel"] = num(r.max_base_accel);
  if (differential) j["max_turn_accel"] = num(r.max_turn_accel);
  j["max_joint_accel"] = num(r.max_joint_accel);
  j["gripper"] = num(r.gripper);
  return j;
}

Json scene_json(const Scene& s) {
  Json obstacles = Json::array();
  for (const Rect& r : s.obstacles) obstacles.push_back(Json{{"center", vec(r.center)}, {"size", vec(r.size)}});
  const ContactMatrix& c = s.contacts;
  return Json{
      {"name", s.name},
      {"dt", num(s.dt)},
      {"duration", num(s.duration)},
      {"world", {{"size", vec(s.world_size)}}},
      {"wind",
       {{"center", vec(s.wind.center)},
        {"phi", num(s.wind.phi)},
        {"phi_noise", num(s.wind.phi_noise)},
        {"weights", {{"circular", num(s.wind.w_circular)}, {"central", num(s.wind.w_central)},
                     {"obstacles", num(s.wind.w_obstacles)}}},
        {"friction", num(s.wind.friction)},
        {"friction_law", s.wind.friction_law == FrictionLaw::kQuadratic ? "quadratic" : "paper"},
        {"turbulence", num(s.wind.turbulence)},
        {"softening", num(s.wind.softening)}}},
      {"obstacles", obstacles},
      {"robot", robot_json(s.robot)},
      {"balloon",
       {{"radius", num(s.balloon.radius)},
        {"start", s.balloon.start ? vec(*s.balloon.start) : Json("random")},
        {"restitution", num(s.balloon.restitution)}}},
      {"observation", {{"noise", num(s.observation_noise)}}},
      {"catch_radius", num(s.catch_radius)},
      {"contacts",
       {{"base_obstacle", c.base_obstacle}, {"base_wall", c.base_wall}, {"base_balloon", c.base_balloon},
        {"link_balloon", c.link_balloon}, {"balloon_obstacle", c.balloon_obstacle}, {"balloon_wall", c.balloon_wall}}}};
}

Json summary_object(const EpisodeSummary& s, bool with_type) {
  Json j = with_type ? Json{{"type", "summary"}} : Json::object();
  const Json fields{{"scene", s.scene},
              {"planner", s.planner},
              {"seed", s.seed},
              {"ticks", s.ticks},
              {"epsilon", num(s.epsilon)},
              {"success", s.success},
              {"caught_at", s.caught_at ? Json(*s.caught_at) : Json(nullptr)},
              {"contacts", contacts_json(s.contacts)},
              {"tick_ms_median", num(s.tick_ms_median)},
              {"tick_ms_p99", num(s.tick_ms_p99)},
              {"nees_mean", s.nees_mean ? num(*s.nees_mean) : Json(nullptr)},
              {"observations_rejected", s.observations_rejected},
              {"faults", fault_counts_json(s.faults)},
              {"interrupted", s.interrupted}};
  for (auto it = fields.begin(); it != fields.end(); ++it) j[it.key()] = it.value();
  return j;
}

// ---- reading ----------------------------------------------------------------------------------

std::string describe(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return "a boolean";
    case Json::value_t::string: return "a string";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return "a number";
    case Json::value_t::array: return "an array of " + std::to_string(j.size());
    case Json::value_t::object: return "an object";
    default: return "an unsupported value";
  }
}

// The reader of one line: every accessor checks the type and names the field on failure.
class Line {
 public:
  Line(const std::string& file, int line, const Json& obj) : file_(file), line_(line), obj_(obj) {}

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw LogError(file_, line_, field, problem);
  }

  void keys(std::initializer_list<const char*> required, std::initializer_list<const char*> optional = {}) const {
    std::set<std::string> known;
    for (const char* k : required) {
      known.insert(k);
      if (!obj_.contains(k)) fail(k, "missing key");
    }
    for (const char* k : optional) known.insert(k);
    for (auto it = obj_.begin(); it != obj_.end(); ++it) {
      if (!known.count(it.key())) fail(printable(it.key(), 60), "unknown key");
    }
  }

  const Json& at(const char* key) const { return obj_.at(key); }
  bool has(const char* key) const { return obj_.contains(key); }

  // A number, or null for a value that was not finite.
  double real(const Json& j, const std::string& field) const {
    if (j.is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (!j.is_number()) fail(field, "wrong type: got " + describe(j) + " (expected a number)");
    return j.get<double>();
  }
  double real(const char* key) const { return real(at(key), key); }

  double finite_real(const char* key) const {
    const double v = real(key);
    if (!std::isfinite(v)) fail(key, "not a finite number");
    return v;
  }

  long long integer(const Json& j, const std::string& field, long long lo, long long hi) const {
    long long v = 0;
    if (j.is_number_unsigned()) {
      const auto u = j.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(hi)) fail(field, "out of range: " + std::to_string(u));
      v = static_cast<long long>(u);
    } else if (j.is_number_integer()) {
      v = j.get<long long>();
    } else {
      fail(field, "wrong type: got " + describe(j) + " (expected a whole number)");
    }
    if (v < lo || v > hi) {
      fail(field, "out of range: " + std::to_string(v) + " (expected " + std::to_string(lo) + " to " +
                      std::to_string(hi) + ")");
    }
    return v;
  }
  int integer(const char* key, long long lo, long long hi) const { return static_cast<int>(integer(at(key), key, lo, hi)); }

  std::uint64_t unsigned64(const char* key) const {
    const Json& j = at(key);
    if (!j.is_number_unsigned()) fail(key, "wrong type: got " + describe(j) + " (expected a whole number >= 0)");
    return j.get<std::uint64_t>();
  }

  bool boolean(const Json& j, const std::string& field) const {
    if (!j.is_boolean()) fail(field, "wrong type: got " + describe(j) + " (expected true or false)");
    return j.get<bool>();
  }
  bool boolean(const char* key) const { return boolean(at(key), key); }

  std::string text(const char* key) const {
    const Json& j = at(key);
    if (!j.is_string()) fail(key, "wrong type: got " + describe(j) + " (expected a string)");
    return j.get<std::string>();
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const Json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != static_cast<std::size_t>(N)) {
      fail(field, "wrong type: got " + describe(j) + " (expected an array of " + std::to_string(N) + " numbers)");
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = real(j[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]");
    return v;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector(const char* key) const { return vector<N>(at(key), key); }

  std::vector<Vec2> points(const char* key) const {
    const Json& j = at(key);
    if (!j.is_array()) fail(key, "wrong type: got " + describe(j) + " (expected an array of [x, y])");
    std::vector<Vec2> out;
    out.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) out.push_back(vector<2>(j[i], std::string(key) + "[" + std::to_string(i) + "]"));
    return out;
  }

  ContactCounts contacts(const char* key) const {
    const Json& j = at(key);
    if (!j.is_object()) fail(key, "wrong type: got " + describe(j) + " (expected an object of counts)");
    Line sub(file_, line_, j);
    const std::string k = key;
    try {
      sub.keys({"base_obstacle", "base_wall", "base_balloon", "link_balloon", "balloon_obstacle", "balloon_wall"});
    } catch (const LogError& e) {
      fail(k + "." + e.field, e.problem);
    }
    constexpr long long kMax = std::numeric_limits<int>::max();
    ContactCounts c;
    c.base_obstacle = static_cast<int>(integer(j.at("base_obstacle"), k + ".base_obstacle", 0, kMax));
    c.base_wall = static_cast<int>(integer(j.at("base_wall"), k + ".base_wall", 0, kMax));
    c.base_balloon = static_cast<int>(integer(j.at("base_balloon"), k + ".base_balloon", 0, kMax));
    c.link_balloon = static_cast<int>(integer(j.at("link_balloon"), k + ".link_balloon", 0, kMax));
    c.balloon_obstacle = static_cast<int>(integer(j.at("balloon_obstacle"), k + ".balloon_obstacle", 0, kMax));
    c.balloon_wall = static_cast<int>(integer(j.at("balloon_wall"), k + ".balloon_wall", 0, kMax));
    return c;
  }

  // The object `key` with exactly the keys `names`, as a Line; a wrong key is named `key.name`.
  Line object(const char* key, std::initializer_list<const char*> names) const {
    const Json& j = at(key);
    if (!j.is_object()) fail(key, "wrong type: got " + describe(j) + " (expected an object)");
    Line sub(file_, line_, j);
    try {
      sub.keys(names);
    } catch (const LogError& e) {
      fail(std::string(key) + "." + e.field, e.problem);
    }
    return sub;
  }

  TickFaults tick_faults(const char* key) const {
    const Line sub = object(key, {"observation_rejected", "covariance_repairs", "solver_failed", "solver_converged"});
    const std::string k = std::string(key) + ".";
    TickFaults f;
    f.observation_rejected = boolean(sub.at("observation_rejected"), k + "observation_rejected");
    f.covariance_repairs = static_cast<int>(
        integer(sub.at("covariance_repairs"), k + "covariance_repairs", 0, std::numeric_limits<int>::max()));
    f.solver_failed = boolean(sub.at("solver_failed"), k + "solver_failed");
    f.solver_converged = boolean(sub.at("solver_converged"), k + "solver_converged");
    return f;
  }

  FaultCounts fault_counts(const char* key) const {
    const Line sub =
        object(key, {"observations_rejected", "covariance_repairs", "solver_failures", "solver_not_converged"});
    const std::string k = std::string(key) + ".";
    constexpr long long kMax = std::numeric_limits<int>::max();
    FaultCounts f;
    f.observations_rejected = static_cast<int>(integer(sub.at("observations_rejected"), k + "observations_rejected", 0, kMax));
    f.covariance_repairs = static_cast<int>(integer(sub.at("covariance_repairs"), k + "covariance_repairs", 0, kMax));
    f.solver_failures = static_cast<int>(integer(sub.at("solver_failures"), k + "solver_failures", 0, kMax));
    f.solver_not_converged = static_cast<int>(integer(sub.at("solver_not_converged"), k + "solver_not_converged", 0, kMax));
    return f;
  }

 private:
  const std::string& file_;
  int line_;
  const Json& obj_;
};

constexpr long long kMaxTicks = 10'000'000;  // the scene loader's own limit

// The header's `drive` (present for a differential base only) repeats the scene's robot.drive and
// sets the size of the tick lines' `robot`. A scene_yaml that does not say the drive (written by a
// scene writer without robot.drive) is a holonomic scene; it then takes the header's.
void read_drive(const Line& in, RobotParams& robot) {
  if (!in.has("drive")) {
    if (robot.drive == Drive::kDifferential) in.fail("drive", "missing key (the scene's robot.drive is differential)");
    return;
  }
  const std::string drive = in.text("drive");
  if (drive != kDifferentialWord) {
    in.fail("drive", "'" + printable(drive, 60) + "' (expected " + kDifferentialWord +
                         ", or no key for a holonomic base)");
  }
  robot.drive = Drive::kDifferential;
}

RecordingHeader read_header(const Line& in, const std::string& file, int line) {
  in.keys({"type", "format", "version", "command", "scene", "scene_yaml", "planner", "seed", "dt", "ticks",
           "phi_told", "phi_true", "particles"},
          {"drive"});
  const int format = in.integer("format", 0, std::numeric_limits<int>::max());
  if (format != kRecordingFormat) {
    in.fail("format", "unsupported format " + std::to_string(format) + " (expected " +
                          std::to_string(kRecordingFormat) + ")");
  }
  RecordingHeader h;
  h.version = in.text("version");
  h.command = in.text("command");
  if (!in.at("scene").is_object()) in.fail("scene", "wrong type: got " + describe(in.at("scene")) + " (expected an object)");
  try {
    h.scene = parse_scene(in.text("scene_yaml"), file + ":" + std::to_string(line) + ": scene_yaml");
  } catch (const SceneError& e) {
    in.fail("scene_yaml", std::string("invalid scene: ") + e.what());
  }
  const Json& planner = in.at("planner");
  if (!planner.is_object()) in.fail("planner", "wrong type: got " + describe(planner) + " (expected an object)");
  {
    Line p(file, line, planner);
    try {
      p.keys({"name", "settings"});
      h.planner = p.text("name");
    } catch (const LogError& e) {
      in.fail("planner." + e.field, e.problem);
    }
    if (!planner.at("settings").is_object()) in.fail("planner.settings", "wrong type (expected an object)");
    h.planner_settings_json = dump(planner.at("settings"));
  }
  h.seed = in.unsigned64("seed");
  // dt and ticks repeat the scene's for readers that do not parse it; they must agree.
  const double dt = in.finite_real("dt");
  if (dt != h.scene.dt) in.fail("dt", "does not match the scene's dt");
  const int ticks = in.integer("ticks", 1, kMaxTicks);
  if (ticks != h.scene.ticks()) in.fail("ticks", "does not match the scene's duration / dt");
  h.phi_told = in.real("phi_told");
  h.phi_true = in.real("phi_true");
  h.particles = in.boolean("particles");
  read_drive(in, h.scene.robot);
  return h;
}

TickRecord read_tick(const Line& in, const RecordingHeader& h) {
  in.keys({"type", "tick", "t", "planner", "mode", "balloon", "observation", "estimate", "cov", "goal", "plan",
           "robot", "control", "ee", "distance", "caught", "contacts", "tick_ms"},
          {"particles", "faults"});
  TickRecord r;
  r.tick = in.integer("tick", 0, kMaxTicks);
  r.t = in.real("t");
  r.planner = in.text("planner");
  r.mode = in.text("mode");
  if (r.mode != "auto" && r.mode != "manual") in.fail("mode", "'" + printable(r.mode, 60) + "' (expected auto or manual)");
  r.balloon = in.vector<4>("balloon");
  r.observation = in.vector<4>("observation");
  const Json& est = in.at("estimate");
  const Json& cov = in.at("cov");
  if (est.is_null() != cov.is_null()) in.fail(est.is_null() ? "cov" : "estimate", "estimate and cov must both be null or both set");
  if (!est.is_null()) {
    r.has_estimate = true;
    r.estimate = in.vector<4>("estimate");
    if (!cov.is_array() || cov.size() != 4) in.fail("cov", "wrong type: got " + describe(cov) + " (expected 4 rows of 4 numbers)");
    for (int i = 0; i < 4; ++i) {
      r.cov.row(i) = in.vector<4>(cov[static_cast<std::size_t>(i)], "cov[" + std::to_string(i) + "]").transpose();
    }
  }
  r.goal = in.vector<2>("goal");
  if (in.has("particles")) {
    if (!h.particles) in.fail("particles", "present although the header says particles: false");
    r.particles = in.points("particles");
  } else if (h.particles) {
    in.fail("particles", "missing key (the header says particles: true)");
  }
  r.ee_path = in.points("plan");
  if (h.scene.robot.drive == Drive::kDifferential) {
    r.robot = in.vector<DifferentialArm::kStates>("robot");
  } else {
    r.robot = in.vector<HolonomicArm::kStates>("robot");
  }
  r.control = in.vector<4>("control");
  r.ee = in.vector<2>("ee");
  r.distance = in.real("distance");
  r.caught = in.boolean("caught");
  r.contacts = in.contacts("contacts");
  r.tick_ms = in.real("tick_ms");
  if (in.has("faults")) r.faults = in.tick_faults("faults");
  r.phi_told = h.phi_told;
  r.phi_true = h.phi_true;
  return r;
}

EpisodeSummary read_summary(const Line& in) {
  in.keys({"type", "scene", "planner", "seed", "ticks", "epsilon", "success", "caught_at", "contacts",
           "tick_ms_median", "tick_ms_p99", "nees_mean", "observations_rejected", "interrupted"},
          {"faults"});
  EpisodeSummary s;
  s.scene = in.text("scene");
  s.planner = in.text("planner");
  s.seed = in.unsigned64("seed");
  s.ticks = in.integer("ticks", 0, kMaxTicks);
  s.epsilon = in.real("epsilon");
  s.success = in.boolean("success");
  if (!in.at("caught_at").is_null()) s.caught_at = in.integer("caught_at", 0, kMaxTicks);
  s.contacts = in.contacts("contacts");
  s.tick_ms_median = in.real("tick_ms_median");
  s.tick_ms_p99 = in.real("tick_ms_p99");
  if (!in.at("nees_mean").is_null()) s.nees_mean = in.real("nees_mean");
  s.observations_rejected = in.integer("observations_rejected", 0, std::numeric_limits<int>::max());
  if (in.has("faults")) {
    s.faults = in.fault_counts("faults");
    if (s.faults.observations_rejected != s.observations_rejected) {
      in.fail("faults.observations_rejected", "does not match observations_rejected");
    }
  } else {
    s.faults.observations_rejected = s.observations_rejected;  // a log older than the key
  }
  s.interrupted = in.boolean("interrupted");
  return s;
}

KeyEvent read_event(const Line& in, int tick_lines) {
  in.keys({"type", "tick", "key", "action"});
  KeyEvent e;
  e.tick = in.integer("tick", 0, kMaxTicks);
  if (e.tick != tick_lines) {
    in.fail("tick", std::to_string(e.tick) + " (expected " + std::to_string(tick_lines) +
                        ", the tick of the next tick line: an event comes just before it)");
  }
  e.key = in.text("key");
  e.action = in.text("action");
  return e;
}

}  // namespace

LogError::LogError(const std::string& file_name, int line_number, const std::string& field_name,
                   const std::string& problem_text)
    : std::runtime_error(file_name + (line_number > 0 ? ":" + std::to_string(line_number) : std::string()) + ": " +
                         field_name + ": " + problem_text),
      file(file_name),
      line(line_number),
      field(field_name),
      problem(problem_text) {}

std::string scene_to_json(const Scene& scene) { return dump(scene_json(scene)); }

std::string header_line(const RecordingHeader& h) {
  Json settings = Json::parse(h.planner_settings_json, nullptr, false);
  if (!settings.is_object()) settings = Json::object();
  Json j{{"type", "header"},
         {"format", kRecordingFormat},
         {"version", h.version},
         {"command", h.command},
         {"scene", scene_json(h.scene)},
         {"scene_yaml", scene_to_yaml(h.scene)},
         {"planner", {{"name", h.planner}, {"settings", settings}}},
         {"seed", h.seed},
         {"dt", num(h.scene.dt)},
         {"ticks", h.scene.ticks()},
         {"phi_told", num(h.phi_told)},
         {"phi_true", num(h.phi_true)},
         {"particles", h.particles}};
  if (h.scene.robot.drive == Drive::kDifferential) j["drive"] = kDifferentialWord;
  return dump(j);
}

std::string tick_line(const TickRecord& r, bool particles) {
  Json j;
  j["type"] = "tick";
  j["tick"] = r.tick;
  j["t"] = num(r.t);
  j["planner"] = r.planner;
  j["mode"] = r.mode;
  j["balloon"] = vec(r.balloon);
  j["observation"] = vec(r.observation);
  if (r.has_estimate) {
    j["estimate"] = vec(r.estimate);
    Json cov = Json::array();
    for (int i = 0; i < 4; ++i) cov.push_back(vec(Vec4(r.cov.row(i).transpose())));
    j["cov"] = cov;
  } else {
    j["estimate"] = nullptr;
    j["cov"] = nullptr;
  }
  j["goal"] = vec(r.goal);
  if (particles) j["particles"] = points(r.particles);
  j["plan"] = points(r.ee_path);
  j["robot"] = vec(r.robot);
  j["control"] = vec(r.control);
  j["ee"] = vec(r.ee);
  j["distance"] = num(r.distance);
  j["caught"] = r.caught;
  j["contacts"] = contacts_json(r.contacts);
  j["tick_ms"] = num(r.tick_ms);
  j["faults"] = tick_faults_json(r.faults);
  return dump(j);
}

std::string summary_line(const EpisodeSummary& s) {
  return dump(summary_object(s, true));
}

std::string summary_json(const EpisodeSummary& s) { return dump(summary_object(s, false)); }

std::string event_line(const KeyEvent& e) {
  return dump(Json{{"type", "event"}, {"tick", e.tick}, {"key", e.key}, {"action", e.action}});
}

LogWriter::LogWriter(const std::string& path, const RecordingHeader& header)
    : path_(path), out_(path, std::ios::binary | std::ios::trunc), particles_(header.particles) {
  if (!out_) throw std::runtime_error(path + ": cannot open for writing");
  put(header_line(header));
}

void LogWriter::put(const std::string& line) {
  out_ << line << '\n';
  if (!out_) throw std::runtime_error(path_ + ": write failed");
}

void LogWriter::write(const TickRecord& r) { put(tick_line(r, particles_)); }
void LogWriter::write_summary(const EpisodeSummary& s) { put(summary_line(s)); }
void LogWriter::write_event(const KeyEvent& e) { put(event_line(e)); }

void LogWriter::close() {
  if (!out_.is_open()) return;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) throw std::runtime_error(path_ + ": write failed");
}

Recording parse_log(const std::string& text, const std::string& file) {
  Recording rec;
  bool have_header = false, have_summary = false;
  int summary_line_no = 0;
  Lines lines(text);
  std::string line;
  while (lines.next(line)) {
    const int line_no = lines.number();
    if (line.empty()) throw LogError(file, line_no, "(line)", "empty line (expected one JSON object per line)");
    if (have_summary) {
      throw LogError(file, line_no, "(line)",
                     "a line after the summary of line " + std::to_string(summary_line_no) + " (expected the end)");
    }
    Json j;
    try {
      j = Json::parse(line);
    } catch (const Json::parse_error& e) {
      // nlohmann's message starts with its own tag and may quote raw bytes: keep only the part after
      // "parse error", made printable.
      std::string what = e.what();
      const std::size_t at = what.find("parse error");
      if (at != std::string::npos) what = what.substr(at);
      throw LogError(file, line_no, "(json)", printable(what, 160));
    } catch (const std::exception& e) {
      throw LogError(file, line_no, "(json)", printable(e.what(), 160));
    }
    if (!j.is_object()) throw LogError(file, line_no, "(line)", "got " + describe(j) + " (expected a JSON object)");
    const Line in(file, line_no, j);
    if (!j.contains("type")) in.fail("type", "missing key");
    const std::string type = in.text("type");
    try {
      if (!have_header) {
        if (type != "header") in.fail("type", "'" + printable(type, 60) + "' on the first line (expected header)");
        rec.header = read_header(in, file, line_no);
        have_header = true;
      } else if (type == "tick") {
        TickRecord r = read_tick(in, rec.header);
        const int expected = static_cast<int>(rec.records.size());
        if (r.tick != expected) {
          in.fail("tick", std::to_string(r.tick) + " (expected " + std::to_string(expected) + ", the ticks are consecutive from 0)");
        }
        if (r.tick > rec.header.scene.ticks()) in.fail("tick", "beyond the scene's " + std::to_string(rec.header.scene.ticks()) + " ticks");
        rec.records.push_back(std::move(r));
      } else if (type == "event") {
        rec.key_events.push_back(read_event(in, static_cast<int>(rec.records.size())));
        rec.events.push_back(dump(j));
      } else if (type == "summary") {
        rec.summary = read_summary(in);
        have_summary = true;
        summary_line_no = line_no;
        if (rec.records.empty()) in.fail("type", "a summary before any tick line");
        if (rec.summary.ticks != rec.records.back().tick) {
          in.fail("ticks", std::to_string(rec.summary.ticks) + " (expected " + std::to_string(rec.records.back().tick) +
                               ", the tick of the last tick line: the final state)");
        }
      } else if (type == "header") {
        in.fail("type", "a second header");
      } else {
        in.fail("type", "'" + printable(type, 60) + "' (expected header, tick, event or summary)");
      }
    } catch (const LogError&) {
      throw;
    } catch (const std::exception& e) {
      // Anything nlohmann or the standard library throws on strange input still names its line.
      in.fail("(line)", printable(e.what(), 160));
    }
  }
  if (!have_header) throw LogError(file, 0, "(file)", "empty log (expected a header line)");
  if (!have_summary) {
    throw LogError(file, lines.number(), "(file)", "no summary line at the end: the log is incomplete");
  }
  return rec;
}

Recording read_log(const std::string& path) {
  // A directory opens as a stream that reads nothing; say what it is rather than "empty log".
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw LogError(path, 0, "(file)", "is a directory (expected a log file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LogError(path, 0, "(file)", "cannot open for reading");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw LogError(path, 0, "(file)", "read failed");
  return parse_log(buf.str(), path);
}

}  // namespace bc
