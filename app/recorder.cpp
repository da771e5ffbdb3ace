#include "app/recorder.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/io/contacts_json.hpp"
#include "app/io/json_reader.hpp"
#include "app/io/json_writer.hpp"
#include "app/io/text.hpp"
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

// One line of JSON in the app's number form (app/io/json_writer.hpp); never throws.
std::string dump(const Json& j) { return json_text(j); }

template <typename V>
Json vec(const V& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(json_number(v[i]));
  return a;
}

Json points(const std::vector<Vec2>& ps) {
  Json a = Json::array();
  for (const Vec2& p : ps) a.push_back(vec(p));
  return a;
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
  if (differential) j["heading"] = json_number(r.heading);
  j["joints"] = vec(r.joints);
  j["base_radius"] = json_number(r.base_radius);
  j["links"] = vec(r.links);
  j["max_base_accel"] = json_number(r.max_base_accel);
  if (differential) j["max_turn_accel"] = json_number(r.max_turn_accel);
  j["max_joint_accel"] = json_number(r.max_joint_accel);
  j["gripper"] = json_number(r.gripper);
  return j;
}

// The scene's observation block. The sensor's losses only when set, as in the scene's YAML, so that
// the log of a scene without them is as before they existed.
Json observation_json(const Scene& s) {
  Json j{{"noise", json_number(s.observation_noise)}};
  if (s.observation_dropout != 0.0) j["dropout"] = json_number(s.observation_dropout);
  if (s.observation_occlusion) j["occlusion"] = true;
  return j;
}

Json scene_json(const Scene& s) {
  Json obstacles = Json::array();
  for (const Rect& r : s.obstacles) obstacles.push_back(Json{{"center", vec(r.center)}, {"size", vec(r.size)}});
  const ContactMatrix& c = s.contacts;
  return Json{
      {"name", s.name},
      {"dt", json_number(s.dt)},
      {"duration", json_number(s.duration)},
      {"world", {{"size", vec(s.world_size)}}},
      {"wind",
       {{"center", vec(s.wind.center)},
        {"phi", json_number(s.wind.phi)},
        {"phi_noise", json_number(s.wind.phi_noise)},
        {"weights", {{"circular", json_number(s.wind.w_circular)}, {"central", json_number(s.wind.w_central)},
                     {"obstacles", json_number(s.wind.w_obstacles)}}},
        {"friction", json_number(s.wind.friction)},
        {"friction_law", s.wind.friction_law == FrictionLaw::kQuadratic ? "quadratic" : "paper"},
        {"turbulence", json_number(s.wind.turbulence)},
        {"softening", json_number(s.wind.softening)}}},
      {"obstacles", obstacles},
      {"robot", robot_json(s.robot)},
      {"balloon",
       {{"radius", json_number(s.balloon.radius)},
        {"start", s.balloon.start ? vec(*s.balloon.start) : Json("random")},
        {"restitution", json_number(s.balloon.restitution)}}},
      {"observation", observation_json(s)},
      {"catch_radius", json_number(s.catch_radius)},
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
              {"epsilon", json_number(s.epsilon)},
              {"success", s.success},
              {"caught_at", s.caught_at ? Json(*s.caught_at) : Json(nullptr)},
              {"contacts", contacts_json(s.contacts)},
              {"tick_ms_median", json_number(s.tick_ms_median)},
              {"tick_ms_p99", json_number(s.tick_ms_p99)},
              {"nees_mean", s.nees_mean ? json_number(*s.nees_mean) : Json(nullptr)},
              {"observations_rejected", s.observations_rejected},
              {"faults", fault_counts_json(s.faults)},
              {"interrupted", s.interrupted}};
  for (auto it = fields.begin(); it != fields.end(); ++it) j[it.key()] = it.value();
  return j;
}

// ---- reading ----------------------------------------------------------------------------------

// A log's problems are LogErrors naming the file and line, worded "wrong type: got X (expected Y)".
class LineErrors final : public JsonErrors {
 public:
  LineErrors(const std::string& file, int line) : file_(file), line_(line) {}

 private:
  void throw_for(const JsonProblem& p) const override { throw LogError(file_, line_, p.field, text(p)); }
  static std::string text(const JsonProblem& p) {
    switch (p.kind) {
      case JsonProblem::Kind::kMissing: return "missing key";
      case JsonProblem::Kind::kUnknownKey: return "unknown key";
      case JsonProblem::Kind::kWrongType: return "wrong type: got " + p.got + " (expected " + p.expected + ")";
      case JsonProblem::Kind::kOutOfRange:
        return "out of range: " + p.got +
               (p.range ? " (expected " + std::to_string(p.range->first) + " to " + std::to_string(p.range->second) + ")"
                        : std::string());
      case JsonProblem::Kind::kInvalid: break;
    }
    return p.message;
  }
  const std::string& file_;
  int line_;
};

using In = JsonReader<Json>;

double finite_number(const In& in) {
  const double v = in.number_or_nan();
  if (!std::isfinite(v)) in.fail(in.path(), "not a finite number");
  return v;
}

int count(const In& in) { return static_cast<int>(in.integer(0, std::numeric_limits<int>::max())); }

template <int N>
Eigen::Matrix<double, N, 1> read_vector(const In& in) {
  if (!in.value().is_array() || in.value().size() != static_cast<std::size_t>(N)) {
    in.wrong_type("an array of " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = in.item(static_cast<std::size_t>(i)).number_or_nan();
  return v;
}

std::vector<Vec2> read_points(const In& in) {
  if (!in.value().is_array()) in.wrong_type("an array of [x, y]");
  std::vector<Vec2> out;
  out.reserve(in.value().size());
  for (std::size_t i = 0; i < in.value().size(); ++i) out.push_back(read_vector<2>(in.item(i)));
  return out;
}

// The log refuses keys other than the six.
ContactCounts read_contacts(const In& in) {
  if (!in.value().is_object()) in.wrong_type("an object of counts");
  in.keys(contact_count_names());
  return read_contact_counts(in);
}

// The object `key` of `in` with exactly the keys `names`.
In object(const In& in, const char* key, std::initializer_list<const char*> names) {
  const In sub = in.at(key);
  if (!sub.value().is_object()) sub.wrong_type("an object");
  sub.keys(names);
  return sub;
}

TickFaults read_tick_faults(const In& in) {
  const In sub = object(in, "faults", {"observation_rejected", "covariance_repairs", "solver_failed", "solver_converged"});
  TickFaults f;
  f.observation_rejected = sub.at("observation_rejected").boolean();
  f.covariance_repairs = count(sub.at("covariance_repairs"));
  f.solver_failed = sub.at("solver_failed").boolean();
  f.solver_converged = sub.at("solver_converged").boolean();
  return f;
}

FaultCounts read_fault_counts(const In& in) {
  const In sub =
      object(in, "faults", {"observations_rejected", "covariance_repairs", "solver_failures", "solver_not_converged"});
  FaultCounts f;
  f.observations_rejected = count(sub.at("observations_rejected"));
  f.covariance_repairs = count(sub.at("covariance_repairs"));
  f.solver_failures = count(sub.at("solver_failures"));
  f.solver_not_converged = count(sub.at("solver_not_converged"));
  return f;
}

constexpr long long kMaxTicks = 10'000'000;  // the scene loader's own limit

// The header's `drive` (present for a differential base only) repeats the scene's robot.drive, as
// dt and ticks repeat theirs, and sets the size of the tick lines' `robot`: the two must agree.
void check_drive(const In& in, const RobotParams& robot) {
  const bool differential = robot.drive == Drive::kDifferential;
  if (!in.has("drive")) {
    if (differential) in.fail("drive", "missing key (the scene's robot.drive is differential)");
    return;
  }
  const std::string drive = in.at("drive").text();
  if (drive != kDifferentialWord) {
    in.fail("drive", "'" + printable(drive, 60) + "' (expected " + kDifferentialWord +
                         ", or no key for a holonomic base)");
  }
  if (!differential) in.fail("drive", "does not match the scene's robot.drive (holonomic)");
}

RecordingHeader read_header(const In& in, const std::string& file, int line) {
  in.keys({"type", "format", "version", "command", "scene", "scene_yaml", "planner", "seed", "dt", "ticks",
           "phi_told", "phi_true", "particles"},
          {"drive", "branch"});
  const int format = static_cast<int>(in.at("format").integer(0, std::numeric_limits<int>::max()));
  if (format != kRecordingFormat) {
    in.fail("format", "unsupported format " + std::to_string(format) + " (expected " +
                          std::to_string(kRecordingFormat) + ")");
  }
  RecordingHeader h;
  h.version = in.at("version").text();
  h.command = in.at("command").text();
  if (!in.at("scene").value().is_object()) in.at("scene").wrong_type("an object");
  try {
    h.scene = parse_scene(in.at("scene_yaml").text(), file + ":" + std::to_string(line) + ": scene_yaml");
  } catch (const SceneError& e) {
    in.fail("scene_yaml", std::string("invalid scene: ") + e.what());
  }
  {
    const In planner = object(in, "planner", {"name", "settings"});
    h.planner = planner.at("name").text();
    const Json& settings = planner.at("settings").value();
    if (!settings.is_object()) in.fail("planner.settings", "wrong type (expected an object)");
    h.planner_settings_json = dump(settings);
  }
  h.seed = in.at("seed").unsigned64();
  // dt and ticks repeat the scene's for readers that do not parse it; they must agree.
  const double dt = finite_number(in.at("dt"));
  if (dt != h.scene.dt) in.fail("dt", "does not match the scene's dt");
  const int ticks = static_cast<int>(in.at("ticks").integer(1, kMaxTicks));
  if (ticks != h.scene.ticks()) in.fail("ticks", "does not match the scene's duration / dt");
  h.phi_told = in.at("phi_told").number_or_nan();
  h.phi_true = in.at("phi_true").number_or_nan();
  h.particles = in.at("particles").boolean();
  check_drive(in, h.scene.robot);
  if (in.has("branch")) {
    const In b = object(in, "branch", {"log", "tick"});
    h.branch_log = b.at("log").text();
    h.branch_tick = static_cast<int>(b.at("tick").integer(0, ticks));
  }
  return h;
}

// A lost observation is `observation: null` with the reason in `observation_lost`; the two come
// together (a log written before the sensor could lose the balloon has neither).
void read_observation(const In& in, TickRecord& r) {
  const In o = in.at("observation");
  if (!in.has("observation_lost")) {
    r.observation = read_vector<4>(o);
    return;
  }
  const In lost = in.at("observation_lost");
  const std::string word = lost.text();
  if (word == observation_loss_name(ObservationLoss::kDropout)) {
    r.observation_lost = ObservationLoss::kDropout;
  } else if (word == observation_loss_name(ObservationLoss::kOcclusion)) {
    r.observation_lost = ObservationLoss::kOcclusion;
  } else {
    in.fail("observation_lost", "'" + printable(word, 60) + "' (expected dropout or occlusion)");
  }
  if (!o.is_null()) in.fail("observation", "not null although observation_lost is given (expected null)");
  r.observation.setConstant(std::numeric_limits<double>::quiet_NaN());
}

TickRecord read_tick(const In& in, const RecordingHeader& h) {
  in.keys({"type", "tick", "t", "planner", "mode", "balloon", "observation", "estimate", "cov", "goal", "plan",
           "robot", "control", "ee", "distance", "caught", "contacts", "tick_ms"},
          {"particles", "faults", "observation_lost", "p_catch"});
  TickRecord r;
  r.tick = static_cast<int>(in.at("tick").integer(0, kMaxTicks));
  r.t = in.at("t").number_or_nan();
  r.planner = in.at("planner").text();
  r.mode = in.at("mode").text();
  if (r.mode != "auto" && r.mode != "manual") in.fail("mode", "'" + printable(r.mode, 60) + "' (expected auto or manual)");
  r.balloon = read_vector<4>(in.at("balloon"));
  read_observation(in, r);
  const In est = in.at("estimate");
  const In cov = in.at("cov");
  if (est.is_null() != cov.is_null()) in.fail(est.is_null() ? "cov" : "estimate", "estimate and cov must both be null or both set");
  if (!est.is_null()) {
    r.has_estimate = true;
    r.estimate = read_vector<4>(est);
    if (!cov.value().is_array() || cov.value().size() != 4) cov.wrong_type("4 rows of 4 numbers");
    for (int i = 0; i < 4; ++i) r.cov.row(i) = read_vector<4>(cov.item(static_cast<std::size_t>(i))).transpose();
  }
  r.goal = read_vector<2>(in.at("goal"));
  // Optional: logs written before the predictor existed lack it; null for a planner without one.
  if (in.has("p_catch")) {
    if (const In p = in.at("p_catch"); !p.is_null()) {
      const double v = p.number();
      if (!(v >= 0.0 && v <= 1.0)) in.fail("p_catch", number_text(v) + " (expected a probability in [0, 1], or null)");
      r.p_catch = v;
    }
  }
  if (in.has("particles")) {
    if (!h.particles) in.fail("particles", "present although the header says particles: false");
    r.particles = read_points(in.at("particles"));
  } else if (h.particles) {
    in.fail("particles", "missing key (the header says particles: true)");
  }
  r.ee_path = read_points(in.at("plan"));
  if (h.scene.robot.drive == Drive::kDifferential) {
    r.robot = read_vector<DifferentialArm::kStates>(in.at("robot"));
  } else {
    r.robot = read_vector<HolonomicArm::kStates>(in.at("robot"));
  }
  r.control = read_vector<4>(in.at("control"));
  r.ee = read_vector<2>(in.at("ee"));
  r.distance = in.at("distance").number_or_nan();
  r.caught = in.at("caught").boolean();
  r.contacts = read_contacts(in.at("contacts"));
  r.tick_ms = in.at("tick_ms").number_or_nan();
  if (in.has("faults")) r.faults = read_tick_faults(in);
  r.phi_told = h.phi_told;
  r.phi_true = h.phi_true;
  return r;
}

EpisodeSummary read_summary(const In& in) {
  in.keys({"type", "scene", "planner", "seed", "ticks", "epsilon", "success", "caught_at", "contacts",
           "tick_ms_median", "tick_ms_p99", "nees_mean", "observations_rejected", "interrupted"},
          {"faults"});
  EpisodeSummary s;
  s.scene = in.at("scene").text();
  s.planner = in.at("planner").text();
  s.seed = in.at("seed").unsigned64();
  s.ticks = static_cast<int>(in.at("ticks").integer(0, kMaxTicks));
  s.epsilon = in.at("epsilon").number_or_nan();
  s.success = in.at("success").boolean();
  if (const In caught_at = in.at("caught_at"); !caught_at.is_null()) {
    s.caught_at = static_cast<int>(caught_at.integer(0, kMaxTicks));
  }
  s.contacts = read_contacts(in.at("contacts"));
  s.tick_ms_median = in.at("tick_ms_median").number_or_nan();
  s.tick_ms_p99 = in.at("tick_ms_p99").number_or_nan();
  if (const In nees = in.at("nees_mean"); !nees.is_null()) s.nees_mean = nees.number();
  s.observations_rejected = count(in.at("observations_rejected"));
  if (in.has("faults")) {
    s.faults = read_fault_counts(in);
    if (s.faults.observations_rejected != s.observations_rejected) {
      in.fail("faults.observations_rejected", "does not match observations_rejected");
    }
  } else {
    s.faults.observations_rejected = s.observations_rejected;  // a log older than the key
  }
  s.interrupted = in.at("interrupted").boolean();
  return s;
}

KeyEvent read_event(const In& in, int tick_lines) {
  in.keys({"type", "tick", "key", "action"});
  KeyEvent e;
  e.tick = static_cast<int>(in.at("tick").integer(0, kMaxTicks));
  if (e.tick != tick_lines) {
    in.fail("tick", std::to_string(e.tick) + " (expected " + std::to_string(tick_lines) +
                        ", the tick of the next tick line: an event comes just before it)");
  }
  e.key = in.at("key").text();
  e.action = in.at("action").text();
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
         {"dt", json_number(h.scene.dt)},
         {"ticks", h.scene.ticks()},
         {"phi_told", json_number(h.phi_told)},
         {"phi_true", json_number(h.phi_true)},
         {"particles", h.particles}};
  if (h.scene.robot.drive == Drive::kDifferential) j["drive"] = kDifferentialWord;
  if (h.branch_log) j["branch"] = Json{{"log", *h.branch_log}, {"tick", h.branch_tick}};
  return dump(j);
}

std::string tick_line(const TickRecord& r, bool particles) {
  Json j;
  j["type"] = "tick";
  j["tick"] = r.tick;
  j["t"] = json_number(r.t);
  j["planner"] = r.planner;
  j["mode"] = r.mode;
  j["balloon"] = vec(r.balloon);
  if (r.observation_lost == ObservationLoss::kNone) {
    j["observation"] = vec(r.observation);
  } else {
    j["observation"] = nullptr;
    j["observation_lost"] = observation_loss_name(r.observation_lost);
  }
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
  j["p_catch"] = r.p_catch ? json_number(*r.p_catch) : Json(nullptr);
  if (particles) j["particles"] = points(r.particles);
  j["plan"] = points(r.ee_path);
  j["robot"] = vec(r.robot);
  j["control"] = vec(r.control);
  j["ee"] = vec(r.ee);
  j["distance"] = json_number(r.distance);
  j["caught"] = r.caught;
  j["contacts"] = contacts_json(r.contacts);
  j["tick_ms"] = json_number(r.tick_ms);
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
    if (!j.is_object()) throw LogError(file, line_no, "(line)", "got " + describe_json(j) + " (expected a JSON object)");
    const LineErrors errors(file, line_no);
    const In in(j, errors);
    const std::string type = in.at("type").text();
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
        rec.record_lines.push_back(line_no);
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
