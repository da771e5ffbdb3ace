// What-if branches: `balloon replay LOG --from K` re-simulates the log to tick K, refusing a log
// that does not reproduce (naming the tick and the field, nothing written), and lets another planner
// or a key script go on from K; play's `b` steps back 10 ticks to the very world of that tick.
// Lines are compared parsed, with the timing fields (tick_ms, tick_ms_median, tick_ms_p99) left out.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/commands.hpp"
#include "app/play.hpp"
#include "app/recorder.hpp"
#include "app_test_util.hpp"
#include "engine/scene_loader.hpp"
#include "planning/model/robot_model.hpp"

namespace bc {
namespace {

namespace fs = std::filesystem;
using test::cli;
using Json = nlohmann::json;

const std::string kPaper = std::string(BC_SOURCE_DIR) + "/assets/scenes/paper.yaml";

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// A log line parsed, without its timing fields.
Json untimed(const std::string& line) {
  Json j = Json::parse(line);
  for (const char* k : {"tick_ms", "tick_ms_median", "tick_ms_p99"}) j.erase(k);
  return j;
}

// `balloon run` of the paper scene, seed 3, with wall-clock timing (as a user's log has it).
std::string run_log(const test::ScratchDir& dir, const std::string& planner, const std::string& name) {
  const std::string path = dir / name;
  const auto r = cli({"run", "--scene", kPaper, "--seed", "3", "--planner", planner, "--log", path, "--quiet"});
  EXPECT_EQ(r.code, kExitOk) << r.err;
  return path;
}

// The tick lines' indices in a log's lines (the header is line 0).
int tick_line_index(const std::vector<std::string>& lines, int tick) {
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const Json j = Json::parse(lines[i]);
    if (j["type"] == "tick" && j["tick"] == tick) return static_cast<int>(i);
  }
  return -1;
}

TEST(Branch, LinesBeforeKAreTheLogsAndTheNewPlannerDrivesFromK) {
  test::ScratchDir dir;
  const std::string original = run_log(dir, "ekf", "ekf.jsonl");
  const auto r = cli({"replay", original, "--from", "40", "--planner", "oracle", "--log", dir / "branch.jsonl", "--quiet"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const std::vector<std::string> a = lines_of(original), b = lines_of(dir / "branch.jsonl");
  const int T = load_scene(kPaper).ticks();
  ASSERT_EQ(b.size(), static_cast<std::size_t>(T + 3));  // header, ticks 0..T, summary
  // Lines 1..40 are ticks 0..39: equal. Tick 40 is the oracle's.
  for (int i = 1; i <= 40; ++i) EXPECT_EQ(untimed(a[i]), untimed(b[i])) << "line " << i;
  for (int i = 41; i <= T; ++i) EXPECT_EQ(Json::parse(b[i])["planner"], "oracle") << "line " << i;
  EXPECT_NE(untimed(a[41]), untimed(b[41]));
  // The state of tick 40 is the log's: only the belief and the choice made there differ.
  for (const char* k : {"balloon", "robot", "ee", "distance", "contacts"}) {
    EXPECT_EQ(Json::parse(a[41])[k], Json::parse(b[41])[k]) << k;
  }
  const Recording rec = read_log(dir / "branch.jsonl");
  EXPECT_EQ(rec.header.command, "replay");
  ASSERT_TRUE(rec.header.branch_log.has_value());
  EXPECT_EQ(*rec.header.branch_log, original);
  EXPECT_EQ(rec.header.branch_tick, 40);
  EXPECT_EQ(rec.header.planner, "ekf");  // the planner at tick 0
  EXPECT_EQ(rec.summary.planner, "oracle");
  // The branch is a log like any other: replay renders it, and branches from it re-simulate.
  const auto again = cli({"replay", dir / "branch.jsonl", "--from", "60", "--planner", "oracle", "--quiet"});
  EXPECT_EQ(again.code, kExitOk) << again.err;
  EXPECT_NE(again.out.find("planner=oracle seed=3"), std::string::npos) << again.out;
}

TEST(Branch, AtTickZeroItIsARunOfTheNewPlannerWithTheSameSeed) {
  test::ScratchDir dir;
  const std::string original = run_log(dir, "ekf", "ekf.jsonl");
  const std::string fresh = run_log(dir, "oracle", "oracle.jsonl");
  const auto r = cli({"replay", original, "--from", "0", "--planner", "oracle", "--log", dir / "branch.jsonl", "--quiet"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const std::vector<std::string> a = lines_of(fresh), b = lines_of(dir / "branch.jsonl");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 1; i < a.size(); ++i) EXPECT_EQ(untimed(a[i]), untimed(b[i])) << "line " << i;
  // The headers differ in the command and the branch only.
  Json ha = Json::parse(a[0]), hb = Json::parse(b[0]);
  EXPECT_EQ(hb["command"], "replay");
  EXPECT_EQ(hb["branch"]["tick"], 0);
  EXPECT_EQ(hb["planner"]["name"], "oracle");
  for (Json* h : {&ha, &hb}) {
    h->erase("command");
    h->erase("branch");
  }
  EXPECT_EQ(ha, hb);
}

TEST(Branch, TheSamePlannerGoingOnFromKReproducesTheWholeLog) {
  test::ScratchDir dir;
  const std::string original = run_log(dir, "ekf-pf", "pf.jsonl");
  const auto r = cli({"replay", original, "--from", "33", "--planner", "ekf-pf", "--log", dir / "branch.jsonl", "--quiet"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const std::vector<std::string> a = lines_of(original), b = lines_of(dir / "branch.jsonl");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 1; i < a.size(); ++i) EXPECT_EQ(untimed(a[i]), untimed(b[i])) << "line " << i;
}

// The log with one number changed: `field` (a top-level array key) index `i` of tick `tick` plus `delta`.
std::string tampered(const test::ScratchDir& dir, const std::string& log, int tick, const char* field, int i,
                     double delta) {
  std::vector<std::string> lines = lines_of(log);
  const int at = tick_line_index(lines, tick);
  EXPECT_GT(at, 0);
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(lines[static_cast<std::size_t>(at)]);
  j[field][static_cast<std::size_t>(i)] = j[field][static_cast<std::size_t>(i)].get<double>() + delta;
  lines[static_cast<std::size_t>(at)] = j.dump();
  const std::string path = dir / "tampered.jsonl";
  std::ofstream out(path, std::ios::binary);
  for (const std::string& l : lines) out << l << "\n";
  return path;
}

TEST(Branch, ALogChangedBeforeKIsRefusedNamingTheTickAndTheFieldWithNothingWritten) {
  test::ScratchDir dir;
  const std::string original = run_log(dir, "ekf", "ekf.jsonl");
  // A change in the 10th significant digit of the balloon's y at tick 12 (line 14 of the file).
  const std::string bad = tampered(dir, original, 12, "balloon", 1, 1e-9);
  const auto before = dir.files();
  const auto r = cli({"replay", bad, "--from", "40", "--planner", "oracle", "--log", dir / "branch.jsonl", "--video",
                      dir / "branch.mp4"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("tampered.jsonl:14: tick 12: balloon[1]: the re-simulation gives"), std::string::npos) << r.err;
  EXPECT_EQ(dir.files(), before);  // no branch, no video, no partial file

  // A command changed: the first difference is that tick's control (the state follows only at 31).
  const std::string bad_control = tampered(dir, original, 30, "control", 0, 0.5);
  const auto rc = cli({"replay", bad_control, "--from", "40", "--planner", "oracle", "--quiet"});
  EXPECT_EQ(rc.code, kExitBadInput);
  EXPECT_NE(rc.err.find(": tick 30: control[0]:"), std::string::npos) << rc.err;

  // The same change at K or after it is not the branch's business: what tick K chose is replaced.
  const std::string late = tampered(dir, original, 40, "control", 0, 0.5);
  const auto ok = cli({"replay", late, "--from", "40", "--planner", "oracle", "--quiet"});
  EXPECT_EQ(ok.code, kExitOk) << ok.err;
  // But the state at K is checked: it follows from the ticks before.
  const std::string moved = tampered(dir, original, 40, "robot", 0, 1e-6);
  const auto no = cli({"replay", moved, "--from", "40", "--planner", "oracle", "--quiet"});
  EXPECT_EQ(no.code, kExitBadInput);
  EXPECT_NE(no.err.find(": tick 40: robot[0]:"), std::string::npos) << no.err;
}

TEST(Branch, FromIsATickOfTheLogAndNeedsSomeoneToTakeOver) {
  test::ScratchDir dir;
  const std::string original = run_log(dir, "naive", "naive.jsonl");
  const int T = load_scene(kPaper).ticks();
  const auto too_far = cli({"replay", original, "--from", std::to_string(T + 1), "--planner", "oracle"});
  EXPECT_EQ(too_far.code, kExitBadInput);
  EXPECT_NE(too_far.err.find("--from: " + std::to_string(T + 1) + " is not a tick of the episode (expected 0 to " +
                             std::to_string(T) + ")"),
            std::string::npos)
      << too_far.err;
  const auto negative = cli({"replay", original, "--from", "-1", "--planner", "oracle"});
  EXPECT_EQ(negative.code, kExitBadInput);
  EXPECT_NE(negative.err.find("--from: -1 is not a tick"), std::string::npos) << negative.err;
  const auto nobody = cli({"replay", original, "--from", "5"});
  EXPECT_EQ(nobody.code, kExitBadInput);
  EXPECT_NE(nobody.err.find("--from needs --planner NAME and/or --keys SCRIPT"), std::string::npos) << nobody.err;
  const auto unknown = cli({"replay", original, "--from", "5", "--planner", "telepathy"});
  EXPECT_EQ(unknown.code, kExitBadInput);
  EXPECT_NE(unknown.err.find("unknown planner 'telepathy'"), std::string::npos) << unknown.err;
  const auto without_from = cli({"replay", original, "--planner", "oracle"});
  EXPECT_EQ(without_from.code, kExitBadInput);
  EXPECT_NE(without_from.err.find("need --from K"), std::string::npos) << without_from.err;
  const auto onto_itself = cli({"replay", original, "--from", "5", "--planner", "oracle", "--log", original});
  EXPECT_EQ(onto_itself.code, kExitBadInput);

  // An episode played to tick 10 and quit: its log ends at 10, and so do the branches from it.
  std::ofstream(dir / "q.keys") << "wait 10\nq\n";
  const auto played = cli({"play", "--scene", kPaper, "--seed", "3", "--planner", "naive", "--keys", dir / "q.keys",
                           "--log", dir / "short.jsonl", "--quiet"});
  ASSERT_EQ(played.code, kExitOk) << played.err;
  const auto beyond = cli({"replay", dir / "short.jsonl", "--from", "11", "--planner", "oracle"});
  EXPECT_EQ(beyond.code, kExitBadInput);
  EXPECT_NE(beyond.err.find("--from: 11 is beyond the log's last tick 10"), std::string::npos) << beyond.err;
  const auto at_end = cli({"replay", dir / "short.jsonl", "--from", "10", "--planner", "oracle", "--quiet"});
  EXPECT_EQ(at_end.code, kExitOk) << at_end.err;
  EXPECT_NE(at_end.out.find("planner=oracle"), std::string::npos) << at_end.out;
  // At T there is nothing left to take over: the episode is the log's.
  const auto at_t = cli({"replay", original, "--from", std::to_string(T), "--planner", "oracle", "--quiet"});
  EXPECT_EQ(at_t.code, kExitOk) << at_t.err;
  EXPECT_NE(at_t.out.find("planner=naive"), std::string::npos) << at_t.out;
}

TEST(Branch, AKeyScriptTakesOverAtKAsInPlay) {
  test::ScratchDir dir;
  const std::string original = run_log(dir, "ekf", "ekf.jsonl");
  std::ofstream(dir / "m.keys") << "m\nright x4\nq\n";
  const auto r = cli({"replay", original, "--from", "20", "--keys", dir / "m.keys", "--log", dir / "branch.jsonl", "--quiet"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const Recording a = read_log(original), b = read_log(dir / "branch.jsonl");
  ASSERT_EQ(b.records.size(), 25u);  // ticks 0..23 and the state 24 where q was taken
  const Scene scene = load_scene(kPaper);
  const double acc = scene.robot.max_base_accel, dt = scene.dt;
  // Four manual ticks at +max_base_accel along x from the logged state of tick 20.
  const Vec8 x20 = a.records[20].robot;
  EXPECT_EQ(b.records[20].robot, x20);
  Vec8 x = x20;
  for (int t = 20; t < 24; ++t) {
    EXPECT_EQ(b.records[static_cast<std::size_t>(t)].mode, "manual") << t;
    x = robot_step(x, Eigen::Vector4d(acc, 0, 0, 0), dt);
  }
  EXPECT_LT((b.records[24].robot - x).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(b.records[24].robot[rx::kBaseVx], x20[rx::kBaseVx] + 4 * acc * dt, 1e-12);
  ASSERT_EQ(b.key_events.size(), 6u);  // m, right x4, q
  EXPECT_EQ(b.key_events[0].tick, 20);
  EXPECT_EQ(b.key_events[0].action, "manual");
  // The manual branch re-simulates as well: its manual ticks are followed from their commands.
  const auto again = cli({"replay", dir / "branch.jsonl", "--from", "24", "--planner", "ekf", "--quiet"});
  EXPECT_EQ(again.code, kExitOk) << again.err;
}

struct Played {
  int code;
  std::vector<TickRecord> seen;  // every record as the session played it
  std::string err;
};

Played play_script(const test::ScratchDir& dir, const std::string& script, const std::string& planner) {
  std::ofstream(dir / "s.keys") << script;
  PlayOptions o;
  o.scene = kPaper;
  o.planner = planner;
  o.seed = 5;
  o.keys = dir / "s.keys";
  o.log = dir / "play.jsonl";
  o.quiet = true;
  o.force = true;  // one log name for the sessions of a test
  Played p;
  o.on_tick = [&](const TickRecord& r) { p.seen.push_back(r); };
  std::ostringstream out, err;
  p.code = play_command(o, out, err);
  p.err = err.str();
  return p;
}

std::string untimed_line(TickRecord r) {
  r.tick_ms = 0.0;
  return tick_line(r, false);
}

TEST(StepBack, BGoesBackTenTicksToTheSameWorldAndTheSamePlannerGoesOnAsBefore) {
  test::ScratchDir dir;
  // ekf-pf: the filter and the particles must be as they were, too.
  const Played p = play_script(dir, "wait 30\nb\nwait 6\nq\n", "ekf-pf");
  ASSERT_EQ(p.code, kExitOk) << p.err;
  // Seen: ticks 0..29, then 20..25 again, then the state 26 at q.
  ASSERT_EQ(p.seen.size(), 30u + 6u + 1u);
  for (int i = 0; i < 6; ++i) {
    const TickRecord& first = p.seen[static_cast<std::size_t>(20 + i)];
    const TickRecord& again = p.seen[static_cast<std::size_t>(30 + i)];
    ASSERT_EQ(again.tick, 20 + i);
    EXPECT_EQ(untimed_line(first), untimed_line(again)) << "tick " << again.tick;
  }
  // The log is the world's history as it ended up: 0..25 once, the step back's event at 20.
  const Recording rec = read_log(dir / "play.jsonl");
  ASSERT_EQ(rec.records.size(), 27u);
  for (int t = 0; t < 26; ++t) {
    EXPECT_EQ(untimed_line(rec.records[static_cast<std::size_t>(t)]), untimed_line(p.seen[static_cast<std::size_t>(t)]))
        << "tick " << t;
  }
  ASSERT_EQ(rec.key_events.size(), 2u);
  EXPECT_EQ(rec.key_events[0].key, "b");
  EXPECT_EQ(rec.key_events[0].tick, 20);
  EXPECT_EQ(rec.key_events[0].action, "back to tick 20");
}

TEST(StepBack, AfterAStepBackThePersonOrAnotherPlannerTakesOver) {
  test::ScratchDir dir;
  // Manual from tick 12: six ticks right, then back from 18 to 8, still manual: three ticks left.
  const Played p = play_script(dir, "wait 12\nm\nright x6\nb\nleft x3\nq\n", "ekf");
  ASSERT_EQ(p.code, kExitOk) << p.err;
  ASSERT_EQ(p.seen.size(), 18u + 3u + 1u);
  const TickRecord& first8 = p.seen[8];
  const TickRecord& again8 = p.seen[18];
  ASSERT_EQ(again8.tick, 8);
  EXPECT_EQ(again8.robot, first8.robot);
  EXPECT_EQ(again8.balloon, first8.balloon);
  EXPECT_EQ(first8.mode, "auto");
  EXPECT_EQ(again8.mode, "manual");
  const Scene scene = load_scene(kPaper);
  const double acc = scene.robot.max_base_accel, dt = scene.dt;
  const Vec8 x11 = robot_step(robot_step(robot_step(first8.robot, {-acc, 0, 0, 0}, dt), {-acc, 0, 0, 0}, dt),
                              {-acc, 0, 0, 0}, dt);
  EXPECT_LT((p.seen.back().robot - x11).cwiseAbs().maxCoeff(), 1e-12);

  // Another planner chosen (p at T-5), then back to T-15: that planner drives from there to T.
  const int T = scene.ticks();
  const Played q = play_script(dir, "wait " + std::to_string(T - 5) + "\np\nb\n", "naive");
  ASSERT_EQ(q.code, kExitOk) << q.err;
  const Recording rec = read_log(dir / "play.jsonl");
  ASSERT_EQ(rec.records.size(), static_cast<std::size_t>(T + 1));
  for (int t = 0; t < T; ++t) {
    EXPECT_EQ(rec.records[static_cast<std::size_t>(t)].planner, t < T - 15 ? "naive" : "ekf") << t;
  }
  // Back from the end of the episode: the ticks from T-10 on run again.
  const Played e = play_script(dir, "wait " + std::to_string(T) + "\nb\nq\n", "naive");
  ASSERT_EQ(e.code, kExitOk) << e.err;
  EXPECT_EQ(read_log(dir / "play.jsonl").records.back().tick, T - 10);
  // Stepping back near the start goes to tick 0.
  const Played z = play_script(dir, "wait 4\nb\nq\n", "naive");
  ASSERT_EQ(z.code, kExitOk) << z.err;
  const Recording zr = read_log(dir / "play.jsonl");
  ASSERT_EQ(zr.records.size(), 1u);
  EXPECT_EQ(zr.key_events[0].action, "back to tick 0");
  EXPECT_EQ(zr.records[0].robot, robot_start_state(scene.robot));
}

}  // namespace
}  // namespace bc
