// The log: records written and read back are bitwise the same (doubles in shortest round-trip form,
// non-finite as null -> NaN); tick lines carry exactly the documented keys; malformed logs give
// `FILE:LINE: field: problem` and nothing but LogError, whatever the bytes.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <yaml-cpp/yaml.h>

#include "app/recorder.hpp"
#include "engine/scene_loader.hpp"
#include "app_test_util.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

bool same_bits(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof a) == 0;
}

template <typename M>
void expect_same_bits(const M& a, const M& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(same_bits(a.data()[i], b.data()[i])) << what << "[" << i << "]: " << a.data()[i] << " vs " << b.data()[i];
  }
}

// Doubles whose decimal forms are hard to round-trip.
std::vector<TickRecord> awkward_records(const Scene& scene, int n) {
  Rng rng(7, Stream::kParticles);
  std::vector<TickRecord> out;
  for (int t = 0; t < n; ++t) {
    TickRecord r = test::synthetic_record(scene, t);
    r.t = t * scene.dt;
    for (int i = 0; i < 4; ++i) {
      r.balloon[i] = rng.normal() * 3.0;
      r.observation[i] = rng.uniform() / 3.0;
      r.estimate[i] = 0.1 + 0.2 * i;
      r.control[i] = rng.normal() * 1e-7;
      for (int j = 0; j < 4; ++j) r.cov(i, j) = rng.normal() * (i == j ? 1.0 : 1e-3);
    }
    for (int i = 0; i < 8; ++i) r.robot[i] = rng.uniform(-10, 10);
    r.robot[3] = -0.0;
    r.balloon[2] = 4.9e-324;  // the smallest denormal
    r.balloon[3] = 1.7976931348623157e308;
    r.observation[1] = std::numeric_limits<double>::quiet_NaN();  // a faulty observation
    r.goal = Vec2(1.0 / 3.0, 2.0 / 3.0);
    r.ee = Vec2(rng.normal(), rng.normal());
    r.distance = rng.uniform();
    r.tick_ms = rng.uniform() * 10.0;
    r.has_estimate = t % 3 != 0;
    if (!r.has_estimate) {
      r.estimate.setZero();
      r.cov.setZero();
    }
    r.caught = t > 2;
    r.contacts.base_wall = t;
    r.contacts.balloon_obstacle = 2 * t;
    r.mode = t == 1 ? "manual" : "auto";
    for (int k = 0; k < 5; ++k) r.particles.push_back(Vec2(rng.normal(), rng.normal()));
    for (int k = 0; k < 4; ++k) r.ee_path.push_back(Vec2(rng.uniform(), rng.uniform()));
    r.phi_told = -1.2345678901234567;
    r.phi_true = -1.0;
    if (t % 2 == 1) r.p_catch = t == 1 ? 1.0 / 3.0 : rng.uniform();  // none on the even ticks
    out.push_back(r);
  }
  return out;
}

RecordingHeader header_for(const Scene& scene, bool particles) {
  RecordingHeader h;
  h.scene = scene;
  h.planner = "ekf-pf";
  h.seed = 18446744073709551615ull;
  h.phi_told = -1.2345678901234567;
  h.phi_true = -1.0;
  h.particles = particles;
  return h;
}

EpisodeSummary summary_for(const std::vector<TickRecord>& recs) {
  EpisodeSummary s;
  s.scene = "paper";
  s.planner = "ekf-pf";
  s.seed = 18446744073709551615ull;
  s.ticks = recs.back().tick;
  s.epsilon = 0.123456789;
  s.caught_at = 3;
  s.tick_ms_median = 1.5;
  s.nees_mean = 4.25;
  return s;
}

std::string write_log(const std::string& path, const RecordingHeader& h, const std::vector<TickRecord>& recs) {
  LogWriter w(path, h);
  for (const TickRecord& r : recs) w.write(r);
  w.write_summary(summary_for(recs));
  w.close();
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Recorder, RecordsRoundTripBitForBit) {
  test::ScratchDir dir;
  Scene scene = paper_scene();
  scene.wind.phi = -0.1 - 0.2;  // not exactly -0.3
  scene.balloon.start = Vec4(1.0 / 7.0, 2.5, -0.0, 1e-9);
  const auto recs = awkward_records(scene, 6);
  write_log(dir / "a.jsonl", header_for(scene, true), recs);
  const Recording back = read_log(dir / "a.jsonl");

  EXPECT_EQ(back.header.seed, 18446744073709551615ull);
  EXPECT_EQ(back.header.version, program_version());
  EXPECT_TRUE(same_bits(back.header.phi_told, -1.2345678901234567));
  // The scene comes back through its YAML text, exactly.
  EXPECT_TRUE(same_bits(back.header.scene.wind.phi, scene.wind.phi));
  ASSERT_TRUE(back.header.scene.balloon.start.has_value());
  expect_same_bits(*back.header.scene.balloon.start, *scene.balloon.start, "start");
  ASSERT_EQ(back.header.scene.obstacles.size(), 4u);
  EXPECT_EQ(back.header.scene.ticks(), 80);

  ASSERT_EQ(back.records.size(), recs.size());
  for (std::size_t k = 0; k < recs.size(); ++k) {
    const TickRecord &a = recs[k], &b = back.records[k];
    SCOPED_TRACE("record " + std::to_string(k));
    EXPECT_EQ(a.tick, b.tick);
    EXPECT_TRUE(same_bits(a.t, b.t));
    EXPECT_EQ(a.planner, b.planner);
    EXPECT_EQ(a.mode, b.mode);
    expect_same_bits(a.balloon, b.balloon, "balloon");
    expect_same_bits(a.observation, b.observation, "observation");
    EXPECT_EQ(a.has_estimate, b.has_estimate);
    expect_same_bits(a.estimate, b.estimate, "estimate");
    expect_same_bits(a.cov, b.cov, "cov");
    expect_same_bits(a.goal, b.goal, "goal");
    expect_same_bits(a.robot, b.robot, "robot");
    expect_same_bits(a.control, b.control, "control");
    expect_same_bits(a.ee, b.ee, "ee");
    EXPECT_TRUE(same_bits(a.distance, b.distance));
    EXPECT_TRUE(same_bits(a.tick_ms, b.tick_ms));
    EXPECT_EQ(a.caught, b.caught);
    EXPECT_EQ(a.contacts.base_wall, b.contacts.base_wall);
    EXPECT_EQ(a.contacts.balloon_obstacle, b.contacts.balloon_obstacle);
    ASSERT_EQ(a.particles.size(), b.particles.size());
    for (std::size_t i = 0; i < a.particles.size(); ++i) expect_same_bits(a.particles[i], b.particles[i], "particles");
    ASSERT_EQ(a.ee_path.size(), b.ee_path.size());
    for (std::size_t i = 0; i < a.ee_path.size(); ++i) expect_same_bits(a.ee_path[i], b.ee_path[i], "plan");
    EXPECT_TRUE(same_bits(a.phi_told, b.phi_told));
    ASSERT_EQ(a.p_catch.has_value(), b.p_catch.has_value());
    if (a.p_catch) {
      EXPECT_TRUE(same_bits(*a.p_catch, *b.p_catch));
    }
  }
  EXPECT_TRUE(std::isnan(back.records[0].observation[1]));
  EXPECT_TRUE(std::signbit(back.records[0].robot[3]));
  EXPECT_EQ(back.summary.ticks, 5);
  EXPECT_EQ(back.summary.caught_at, std::optional<int>(3));
  EXPECT_TRUE(same_bits(*back.summary.nees_mean, 4.25));
}

TEST(Recorder, TickLinesHaveExactlyTheDocumentedKeys) {
  const Scene scene = paper_scene();
  const auto recs = awkward_records(scene, 2);
  const std::set<std::string> base = {"type", "tick", "t", "planner", "mode", "balloon", "observation",
                                      "estimate", "cov", "goal", "plan", "robot", "control", "ee",
                                      "distance", "caught", "contacts", "tick_ms", "faults", "p_catch"};
  for (bool particles : {false, true}) {
    const auto j = nlohmann::json::parse(tick_line(recs[1], particles));
    std::set<std::string> keys;
    for (auto it = j.begin(); it != j.end(); ++it) keys.insert(it.key());
    std::set<std::string> expected = base;
    if (particles) expected.insert("particles");
    EXPECT_EQ(keys, expected);
    EXPECT_EQ(j["robot"].size(), 8u);
    EXPECT_EQ(j["cov"].size(), 4u);
    EXPECT_EQ(j["cov"][2].size(), 4u);
    EXPECT_EQ(j["contacts"].size(), 6u);
  }
  // No estimate: both null.
  const auto j0 = nlohmann::json::parse(tick_line(recs[0], false));
  EXPECT_TRUE(j0["estimate"].is_null());
  EXPECT_TRUE(j0["cov"].is_null());
  EXPECT_TRUE(j0["observation"][1].is_null());  // NaN
  EXPECT_TRUE(j0["p_catch"].is_null());            // no forecast on that tick
}

// The message of parsing `text`, or "" if it parsed.
std::string error_of(const std::string& text) {
  try {
    parse_log(text, "t.jsonl");
    return "";
  } catch (const LogError& e) {
    return e.what();
  }
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) out.push_back(l);
  return out;
}

std::string join_lines(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += l + "\n";
  return s;
}

TEST(Recorder, LogsWithoutPCatchStillReadAndABadOneIsNamed) {
  test::ScratchDir dir;
  const Scene scene = paper_scene();
  const auto recs = awkward_records(scene, 3);
  const std::string text = write_log(dir / "a.jsonl", header_for(scene, false), recs);
  std::vector<std::string> lines = lines_of(text);
  ASSERT_NE(lines[2].find("\"p_catch\":0.3333333333333333,"), std::string::npos) << lines[2];
  // A log written before the field existed: every tick line without it.
  std::vector<std::string> old = lines;
  for (auto& l : old) {
    auto j = nlohmann::ordered_json::parse(l);
    j.erase("p_catch");
    l = j.dump();
  }
  const Recording back = parse_log(join_lines(old), "old.jsonl");
  ASSERT_EQ(back.records.size(), recs.size());
  for (const auto& r : back.records) EXPECT_FALSE(r.p_catch.has_value());
  // A forecast that is no probability: the file, the line and the field.
  std::vector<std::string> bad = lines;
  const std::string key = "\"p_catch\":";
  bad[2].replace(bad[2].find(key + "0.3333333333333333"), key.size() + 18, key + "1.25");
  EXPECT_NE(error_of(join_lines(bad)).find("t.jsonl:3: p_catch: 1.25 (expected a probability in [0, 1], or null)"),
            std::string::npos)
      << error_of(join_lines(bad));
}

TEST(Recorder, MalformedLinesNameTheirFileLineAndField) {
  test::ScratchDir dir;
  const Scene scene = paper_scene();
  const auto recs = awkward_records(scene, 3);
  const std::string good = write_log(dir / "a.jsonl", header_for(scene, false), recs);
  ASSERT_EQ(error_of(good), "");
  auto lines = lines_of(good);
  ASSERT_EQ(lines.size(), 5u);  // header, 3 ticks, summary

  auto edit = [&](int line, const std::function<void(nlohmann::ordered_json&)>& f) {
    auto v = lines;
    auto j = nlohmann::ordered_json::parse(v[static_cast<std::size_t>(line - 1)]);
    f(j);
    v[static_cast<std::size_t>(line - 1)] = j.dump();
    return error_of(join_lines(v));
  };
  EXPECT_EQ(edit(3, [](auto& j) { j["balloon"] = "up"; }),
            "t.jsonl:3: balloon: wrong type: got a string (expected an array of 4 numbers)");
  EXPECT_EQ(edit(3, [](auto& j) { j["robot"][7] = true; }),
            "t.jsonl:3: robot[7]: wrong type: got a boolean (expected a number)");
  EXPECT_EQ(edit(4, [](auto& j) { j.erase("tick_ms"); }), "t.jsonl:4: tick_ms: missing key");
  EXPECT_EQ(edit(4, [](auto& j) { j["extra"] = 1; }), "t.jsonl:4: extra: unknown key");
  EXPECT_EQ(edit(4, [](auto& j) { j["tick"] = 5; }),
            "t.jsonl:4: tick: 5 (expected 2, the ticks are consecutive from 0)");
  EXPECT_EQ(edit(2, [](auto& j) { j["contacts"]["base_wall"] = -1; }),
            "t.jsonl:2: contacts.base_wall: out of range: -1 (expected 0 to 2147483647)");
  EXPECT_EQ(edit(2, [](auto& j) { j["contacts"]["base_wall"] = 2147483648u; }),
            "t.jsonl:2: contacts.base_wall: out of range: 2147483648");
  EXPECT_EQ(edit(2, [](auto& j) { j["contacts"]["pair"] = 0; }), "t.jsonl:2: contacts.pair: unknown key");
  EXPECT_EQ(edit(2, [](auto& j) { j["faults"]["solver_failed"] = 1; }),
            "t.jsonl:2: faults.solver_failed: wrong type: got a number (expected true or false)");
  EXPECT_EQ(edit(3, [](auto& j) { j["cov"][1] = nullptr; }),  // tick 1 has an estimate
            "t.jsonl:3: cov[1]: wrong type: got null (expected an array of 4 numbers)");
  EXPECT_EQ(edit(1, [](auto& j) { j["format"] = 99; }), "t.jsonl:1: format: unsupported format 99 (expected 1)");
  EXPECT_NE(edit(1, [](auto& j) { j["scene_yaml"] = "dt: [1"; }).find("t.jsonl:1: scene_yaml: invalid scene: "),
            std::string::npos);

  auto truncated = lines;
  truncated[2].resize(truncated[2].size() / 2);
  EXPECT_EQ(error_of(join_lines(truncated)).rfind("t.jsonl:3: (json): parse error", 0), 0u) << error_of(join_lines(truncated));
  auto no_summary = lines;
  no_summary.pop_back();
  EXPECT_EQ(error_of(join_lines(no_summary)), "t.jsonl:4: (file): no summary line at the end: the log is incomplete");
  EXPECT_EQ(error_of(""), "t.jsonl: (file): empty log (expected a header line)");
  EXPECT_EQ(error_of("[1,2]\n"), "t.jsonl:1: (line): got an array of 2 (expected a JSON object)");
  try {
    read_log(dir / "missing.jsonl");
    FAIL();
  } catch (const LogError& e) {
    EXPECT_EQ(std::string(e.what()), dir / "missing.jsonl" + ": (file): cannot open for reading");
  }
}

TEST(Recorder, MutatedLogsThrowOnlyLogError) {
  // A small deterministic fuzz: flip, insert and delete bytes of a valid log.
  test::ScratchDir dir;
  const Scene scene = paper_scene();
  const std::string good = write_log(dir / "a.jsonl", header_for(scene, true), awkward_records(scene, 2));
  Rng rng(11, Stream::kParticles);
  int errors = 0;
  for (int k = 0; k < 300; ++k) {
    std::string s = good;
    const int edits = 1 + static_cast<int>(rng.uniform() * 4);
    for (int e = 0; e < edits; ++e) {
      const auto pos = static_cast<std::size_t>(rng.uniform() * static_cast<double>(s.size()));
      const char c = static_cast<char>(rng.next() & 0xff);
      switch (rng.next() % 3) {
        case 0: s[pos] = c; break;
        case 1: s.insert(pos, 1, c); break;
        default: s.erase(pos, 1 + rng.next() % 40); break;
      }
    }
    try {
      parse_log(s, "f.jsonl");
    } catch (const LogError& e) {
      ++errors;
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("f.jsonl", 0), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  EXPECT_GT(errors, 200);
}

}  // namespace
}  // namespace bc

namespace bc {
namespace {

// The header's `scene` object must mirror the YAML schema key for key and value for value: walk the
// YAML that scene_to_yaml writes (parsed by yaml-cpp, independently of the app's JSON) alongside it.
void expect_mirrors(const YAML::Node& y, const nlohmann::json& j, const std::string& path) {
  if (y.IsMap()) {
    ASSERT_TRUE(j.is_object()) << path;
    std::set<std::string> yk, jk;
    for (const auto& kv : y) yk.insert(kv.first.as<std::string>());
    for (auto it = j.begin(); it != j.end(); ++it) jk.insert(it.key());
    EXPECT_EQ(yk, jk) << path;
    for (const auto& kv : y) {
      const std::string k = kv.first.as<std::string>();
      if (j.contains(k)) expect_mirrors(kv.second, j[k], path + "." + k);
    }
  } else if (y.IsSequence()) {
    ASSERT_TRUE(j.is_array()) << path;
    ASSERT_EQ(y.size(), j.size()) << path;
    for (std::size_t i = 0; i < y.size(); ++i) expect_mirrors(y[i], j[i], path + "[" + std::to_string(i) + "]");
  } else {
    ASSERT_TRUE(y.IsScalar()) << path;
    if (j.is_number()) {
      EXPECT_EQ(y.as<double>(), j.get<double>()) << path;
    } else if (j.is_boolean()) {
      EXPECT_EQ(y.as<bool>(), j.get<bool>()) << path;
    } else {
      ASSERT_TRUE(j.is_string()) << path;
      EXPECT_EQ(y.as<std::string>(), j.get<std::string>()) << path;
    }
  }
}

TEST(Recorder, TheHeadersSceneObjectMirrorsTheYamlSchema) {
  Scene s = paper_scene();
  s.wind.friction_law = FrictionLaw::kQuadratic;
  s.contacts.base_wall = false;
  s.balloon.start = Vec4(1.0, 2.0, 0.5, -0.25);
  for (const Scene& scene : {paper_scene(), s}) {
    const YAML::Node y = YAML::Load(scene_to_yaml(scene));
    const auto j = nlohmann::json::parse(scene_to_json(scene));
    expect_mirrors(y, j, "scene");
  }
}

}  // namespace
}  // namespace bc
