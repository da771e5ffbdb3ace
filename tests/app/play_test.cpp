// `balloon play` driven by keyboard scripts, checked through its log: pausing and stepping reach the
// tick counted by hand, `p` switches the planner on the tick it is taken, manual keys move the base
// by the integrated accelerations, the shipped manual catch catches, `r` restarts with the next
// seed, a bad script is refused before anything runs, and the same script gives the same bytes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/keys.hpp"
#include "app/play.hpp"
#include "app/recorder.hpp"
#include "app/renderer.hpp"
#include "app_test_util.hpp"
#include "engine/scene_loader.hpp"
#include "planning/model/robot_model.hpp"

namespace bc {
namespace {

using test::cli;

namespace fs = std::filesystem;

const std::string kPaper = std::string(BC_SOURCE_DIR) + "/assets/scenes/paper.yaml";
const std::string kKeysDir = std::string(BC_SOURCE_DIR) + "/assets/keys/";

struct Result {
  int code;
  std::string out, err;
};

Result play(const PlayOptions& o) {
  std::ostringstream out, err;
  const int code = play_command(o, out, err);
  return {code, out.str(), err.str()};
}

std::string write_script(const test::ScratchDir& dir, const std::string& text, const std::string& name = "s.keys") {
  const std::string path = dir / name;
  std::ofstream(path) << text;
  return path;
}

PlayOptions scripted(const test::ScratchDir& dir, const std::string& script, const std::string& planner = "naive") {
  PlayOptions o;
  o.scene = kPaper;
  o.planner = planner;
  o.seed = 4;
  o.keys = write_script(dir, script);
  o.log = dir / "play.jsonl";
  o.quiet = true;
  return o;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Play, PauseThenTenStepsReachesExactlyTickTen) {
  test::ScratchDir dir;
  // The wait while paused advances nothing; q ends the episode at the tick reached.
  const Result r = play(scripted(dir, "space\nn x10\nwait 5\nq\n"));
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const Recording rec = read_log(dir / "play.jsonl");
  EXPECT_EQ(rec.header.command, "play");
  ASSERT_EQ(rec.records.size(), 11u);  // ticks 0..10, the last the state reached
  EXPECT_EQ(rec.records.back().tick, 10);
  EXPECT_EQ(rec.summary.ticks, 10);
  EXPECT_TRUE(rec.summary.interrupted);
  // pause at 0, one step at each of 0..9, quit at 10.
  ASSERT_EQ(rec.key_events.size(), 12u);
  EXPECT_EQ(rec.key_events[0].key, "space");
  EXPECT_EQ(rec.key_events[0].action, "pause");
  EXPECT_EQ(rec.key_events[0].tick, 0);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(rec.key_events[static_cast<std::size_t>(1 + i)].action, "step");
    EXPECT_EQ(rec.key_events[static_cast<std::size_t>(1 + i)].tick, i);
  }
  EXPECT_EQ(rec.key_events[11].key, "q");
  EXPECT_EQ(rec.key_events[11].tick, 10);
  EXPECT_NE(r.out.find("interrupted=true ticks=10"), std::string::npos) << r.out;
}

TEST(Play, TheEndOfAScriptResumesAndRunsOnToT) {
  test::ScratchDir dir;
  const Result r = play(scripted(dir, "space\nn x3\n"));
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const Recording rec = read_log(dir / "play.jsonl");
  const int T = load_scene(kPaper).ticks();
  EXPECT_EQ(rec.records.back().tick, T);
  EXPECT_FALSE(rec.summary.interrupted);
  // Without a key, nothing but the planner drives: every tick is auto.
  for (const TickRecord& t : rec.records) EXPECT_EQ(t.mode, "auto");
}

TEST(Play, PlannerKeySwitchesThePlannerOnTheTickItIsTaken) {
  test::ScratchDir dir;
  const Result r = play(scripted(dir, "wait 7\np\nwait 3\np\nwait 2\nq\n", "naive"));
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const Recording rec = read_log(dir / "play.jsonl");
  EXPECT_EQ(rec.header.planner, "naive");
  ASSERT_EQ(rec.records.size(), 13u);
  for (const TickRecord& t : rec.records) {
    const char* expected = t.tick < 7 ? "naive" : t.tick < 10 ? "ekf" : "ekf-pf";
    EXPECT_EQ(t.planner, expected) << "tick " << t.tick;
    // Only planners with a filter log an estimate.
    EXPECT_EQ(t.has_estimate, t.tick >= 7) << "tick " << t.tick;
  }
  EXPECT_EQ(rec.summary.planner, "ekf-pf");
  ASSERT_GE(rec.key_events.size(), 2u);
  EXPECT_EQ(rec.key_events[0].tick, 7);
  EXPECT_EQ(rec.key_events[0].action, "planner ekf");
  EXPECT_EQ(rec.key_events[1].tick, 10);
  EXPECT_EQ(rec.key_events[1].action, "planner ekf-pf");
  // The event lines come just before the tick line of their tick.
  const std::string text = slurp(dir / "play.jsonl");
  const std::size_t ev = text.find("\"key\":\"p\"");
  ASSERT_NE(ev, std::string::npos);
  EXPECT_LT(text.find("\"tick\":6,"), ev);
  EXPECT_GT(text.find("{\"type\":\"tick\",\"tick\":7,"), ev);
}

TEST(Play, SettingsReachEveryPlannerTheKeysSwitchToAndTheLog) {
  test::ScratchDir dir;
  PlayOptions o = scripted(dir, "wait 3\np\np\nwait 8\nq\n", "naive");
  o.settings = {{"predictor.particles", 30}};
  o.particles = true;  // into the log, to count them
  o.quiet = false;
  const Result r = play(o);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(r.err.rfind("planner settings: predictor.particles=30 (the rest at their defaults)\n", 0), 0u) << r.err;
  const Recording rec = read_log(dir / "play.jsonl");
  EXPECT_EQ(rec.header.planner_settings_json, R"({"predictor.particles":30})");
  // The ekf-pf that `p p` switched to from naive predicts with 30 particles.
  int predicted = 0;
  for (const TickRecord& t : rec.records) {
    if (t.planner != "ekf-pf" || t.particles.empty()) continue;
    ++predicted;
    EXPECT_EQ(t.particles.size(), 30u) << "tick " << t.tick;
  }
  EXPECT_GT(predicted, 0);
  // Bad settings are refused before anything runs.
  o.settings = {{"predictor.particles", 0}};
  o.log = dir / "bad.jsonl";
  const Result bad = play(o);
  EXPECT_EQ(bad.code, kExitBadInput);
  EXPECT_NE(bad.err.find("balloon play: --set: predictor.particles: 0 is out of range"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "bad.jsonl"));
}

TEST(Play, ManualKeysMoveTheBaseByTheIntegratedAccelerations) {
  test::ScratchDir dir;
  const Result r = play(scripted(dir, "m\nright x5\nup x3\nwait 4\nleft x2\na x2\nw\nm\nwait 1\nq\n"));
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const Recording rec = read_log(dir / "play.jsonl");
  const Scene scene = load_scene(kPaper);
  const double a = scene.robot.max_base_accel, j = scene.robot.max_joint_accel, dt = scene.dt;
  ASSERT_EQ(rec.records.size(), 19u);  // 5 + 3 + 4 + 2 + 2 + 1 + 1 ticks, then the final state

  // Closed form of the first five ticks at +a along x (v += a dt; x += v dt):
  // v_k = k a dt, x_k = x_0 + a dt^2 k (k + 1) / 2.
  const Vec8 x0 = robot_start_state(scene.robot);
  EXPECT_EQ(rec.records[0].robot, x0);
  EXPECT_NEAR(rec.records[5].robot[rx::kBaseVx], 5 * a * dt, 1e-12);
  EXPECT_NEAR(rec.records[5].robot[rx::kBaseX], x0[rx::kBaseX] + a * dt * dt * 15, 1e-12);
  EXPECT_NEAR(rec.records[5].robot[rx::kBaseY], x0[rx::kBaseY], 1e-12);

  // The whole script by hand: the command each key stands for, through the robot model.
  std::vector<Eigen::Vector4d> u;
  auto hold = [&](const Eigen::Vector4d& c, int n) { u.insert(u.end(), static_cast<std::size_t>(n), c); };
  hold({a, 0, 0, 0}, 5);
  hold({0, a, 0, 0}, 3);
  hold({0, 0, 0, 0}, 4);  // wait in manual mode: no command, the robot coasts
  hold({-a, 0, 0, 0}, 2);
  hold({0, 0, j, 0}, 2);
  hold({0, 0, 0, j}, 1);
  Vec8 x = x0;
  for (std::size_t t = 0; t < u.size(); ++t) {
    EXPECT_EQ(rec.records[t].mode, "manual") << t;
    EXPECT_EQ(rec.records[t].control, u[t]) << t;
    EXPECT_LT((rec.records[t].robot - x).cwiseAbs().maxCoeff(), 1e-12) << "tick " << t;
    x = robot_step(x, u[t], dt);
  }
  EXPECT_LT((rec.records[17].robot - x).cwiseAbs().maxCoeff(), 1e-12);
  // Back in auto mode the planner commands tick 17.
  EXPECT_EQ(rec.records[17].mode, "auto");
  // After 5 ticks +a, 2 ticks -a: 3 a dt along x; 3 a dt along y.
  EXPECT_NEAR(x[rx::kBaseVx], 3 * a * dt, 1e-12);
  EXPECT_NEAR(x[rx::kBaseVy], 3 * a * dt, 1e-12);
  EXPECT_EQ(rec.key_events[1].action, "base +x");
}

TEST(Play, MotionKeysWhilePausedOrInAutoModeMoveNothing) {
  test::ScratchDir dir;
  // Paused: the key is ignored and takes no tick. Auto mode: it is held for a tick, the planner drives.
  const Result r = play(scripted(dir, "space\nright x3\nspace\nleft x2\nq\n"));
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const Recording rec = read_log(dir / "play.jsonl");
  ASSERT_EQ(rec.records.size(), 3u);
  EXPECT_EQ(rec.records[0].mode, "auto");
  std::vector<std::string> actions;
  for (const KeyEvent& e : rec.key_events) actions.push_back(e.action);
  EXPECT_EQ(actions, (std::vector<std::string>{"pause", "ignored: paused", "ignored: paused", "ignored: paused", "resume",
                                               "ignored: auto mode", "ignored: auto mode", "quit"}));
}

// The seed written in the shipped script's header: `--seed N`.
std::uint64_t documented_seed(const std::string& script) {
  const std::string text = slurp(script);
  const std::size_t at = text.find("--seed ");
  if (at == std::string::npos) return 0;
  return std::strtoull(text.c_str() + at + 7, nullptr, 10);
}

TEST(Play, TheShippedManualCatchCatchesTheBalloon) {
  test::ScratchDir dir;
  PlayOptions o;
  o.scene = kPaper;
  o.keys = kKeysDir + "manual-catch.keys";
  o.seed = documented_seed(o.keys);
  ASSERT_EQ(o.seed, 1u);
  o.planner = "naive";  // in manual mode the planner only draws: the episode is the same for all
  o.log = dir / "catch.jsonl";
  o.quiet = true;
  const Result r = play(o);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const Recording rec = read_log(o.log);
  const Scene scene = load_scene(kPaper);
  ASSERT_EQ(rec.records.back().tick, scene.ticks());
  std::optional<int> first;
  for (const TickRecord& t : rec.records) {
    if (t.tick < scene.ticks()) {
      EXPECT_EQ(t.mode, "manual") << t.tick;
    }
    if (!first && t.caught) first = t.tick;
  }
  ASSERT_TRUE(first.has_value()) << "never caught";
  // The catch is the robot's: d <= catch_radius on the first caught tick, recomputed from the log.
  const TickRecord& c = rec.records[static_cast<std::size_t>(*first)];
  EXPECT_LE((end_effector(scene.robot, c.robot) - c.balloon.head<2>()).norm(), scene.catch_radius);
  EXPECT_EQ(rec.summary.caught_at, first);
  // ... and it is still held at T.
  const TickRecord& last = rec.records.back();
  EXPECT_LE((end_effector(scene.robot, last.robot) - last.balloon.head<2>()).norm(), scene.catch_radius);
  EXPECT_TRUE(rec.summary.success);
  EXPECT_NE(r.out.find("success=true"), std::string::npos) << r.out;
}

TEST(Play, TheSameScriptGivesTheSameLogBytes) {
  test::ScratchDir dir;
  PlayOptions o;
  o.scene = kPaper;
  o.keys = kKeysDir + "tour.keys";
  o.quiet = true;
  o.log = dir / "a/tour.jsonl";
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  ASSERT_EQ(play(o).code, kExitOk);
  o.log = dir / "b/tour.jsonl";
  ASSERT_EQ(play(o).code, kExitOk);
  const std::string a = slurp(dir / "a/tour.jsonl"), b = slurp(dir / "b/tour.jsonl");
  ASSERT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == b) << "the logs differ";
  // The tour's snapshot went next to the log; it switched planners and took its keys.
  EXPECT_TRUE(fs::exists(dir / "a/snapshot-seed1-tick-0050.png"));
  const Recording rec = read_log(dir / "a/tour.jsonl");
  std::set<std::string> planners;
  for (const TickRecord& t : rec.records) planners.insert(t.planner);
  EXPECT_EQ(planners.size(), 4u);
  EXPECT_GE(rec.key_events.size(), 20u);
  EXPECT_EQ(rec.records.back().tick, load_scene(kPaper).ticks());
}

TEST(Play, RestartStartsTheNextSeedAndTheLogHoldsTheLastEpisode) {
  test::ScratchDir dir;
  const Result r = play(scripted(dir, "wait 3\nr\nwait 2\nq\n"));
  ASSERT_EQ(r.code, kExitOk) << r.err;
  // One summary line per episode: the first left at tick 3.
  EXPECT_NE(r.out.find("seed=4 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ticks=3 restarted=true\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("seed=5 "), std::string::npos) << r.out;
  const Recording rec = read_log(dir / "play.jsonl");
  EXPECT_EQ(rec.header.seed, 5u);
  EXPECT_EQ(rec.records.size(), 3u);
  ASSERT_EQ(rec.key_events.size(), 2u);
  EXPECT_EQ(rec.key_events[0].tick, 0);
  EXPECT_EQ(rec.key_events[0].action, "restart seed 5");
  // The restarted episode is the one a fresh play of seed 5 gives.
  test::ScratchDir dir2;
  PlayOptions o = scripted(dir2, "wait 2\nq\n");
  o.seed = 5;
  ASSERT_EQ(play(o).code, kExitOk);
  const Recording fresh = read_log(o.log);
  ASSERT_EQ(fresh.records.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(fresh.records[i].balloon, rec.records[i].balloon) << i;
}

TEST(Play, ABadScriptIsRefusedBeforeAnythingRuns) {
  for (const std::string& text : {std::string("space\nn x10\njump\n"), std::string("wait 2\nn x0\n"),
                                  std::string("\n\nwait\n"), std::string("left x3 right\n")}) {
    test::ScratchDir dir;
    PlayOptions o = scripted(dir, text);
    o.render.video = dir / "v.mp4";
    const Result r = play(o);
    EXPECT_EQ(r.code, kExitBadInput) << text;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind(o.keys + ":", 0), 0u) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(dir.files(), std::vector<std::string>{"s.keys"}) << text;
  }
  test::ScratchDir dir;
  PlayOptions o = scripted(dir, "q\n");
  o.keys = dir / "missing.keys";
  const Result r = play(o);
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_EQ(r.err, o.keys + ": cannot open for reading\n");
}

TEST(Play, TheLogReaderChecksEventLines) {
  test::ScratchDir dir;
  ASSERT_EQ(play(scripted(dir, "wait 2\n3\nq\n")).code, kExitOk);
  const std::string good = slurp(dir / "play.jsonl");
  const std::string line = "{\"type\":\"event\",\"tick\":2,\"key\":\"3\",\"action\":\"goal off\"}";
  ASSERT_NE(good.find(line + "\n"), std::string::npos) << good;
  const auto bad = [&](const std::string& replacement) {
    std::string text = good;
    text.replace(text.find(line), line.size(), replacement);
    return text;
  };
  const int event_line = 4;  // header, ticks 0 and 1, then the event
  for (const std::string& b : {std::string("{\"type\":\"event\",\"tick\":1,\"key\":\"3\",\"action\":\"goal off\"}"),
                               std::string("{\"type\":\"event\",\"tick\":2,\"key\":3,\"action\":\"goal off\"}"),
                               std::string("{\"type\":\"event\",\"tick\":2,\"key\":\"3\"}")}) {
    try {
      parse_log(bad(b), "p.jsonl");
      ADD_FAILURE() << "accepted " << b;
    } catch (const LogError& e) {
      EXPECT_EQ(e.line, event_line) << e.what();
    }
  }
}

TEST(PlayCli, HelpListsTheKeyMapAndTheOptionsReachTheCommand) {
  const test::CliResult h = cli({"play", "--help"});
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--planner NAME=ekf-pf"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("--keys SCRIPT"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("--window"), std::string::npos) << h.out;
  for (const KeyInfo& k : key_map()) EXPECT_NE(h.out.find(std::string("  ") + k.name + " "), std::string::npos) << k.name;
  for (const std::vector<std::string>& args : {std::vector<std::string>{"play"}, {"play", "--scene", kPaper, "--seed", "-1"},
                                               {"play", "--scene", kPaper, "--bogus"}}) {
    const test::CliResult r = cli(args);
    EXPECT_EQ(r.code, 2) << args.back();
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  test::ScratchDir dir;
  const std::string keys = write_script(dir, "m\nup x2\nq\n");
  const test::CliResult r = cli({"play", "--scene", kPaper, "--seed", "9", "--planner", "oracle", "--keys", keys, "--log",
                           dir / "c.jsonl", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("scene=paper planner=oracle seed=9 ", 0), 0u) << r.out;
  const Recording rec = read_log(dir / "c.jsonl");
  ASSERT_EQ(rec.records.size(), 3u);
  EXPECT_EQ(rec.records[1].mode, "manual");
  EXPECT_EQ(rec.records[1].planner, "oracle");
}

TEST(Play, TheScoreLineHasARowOfItsOwnInPlaysTallerHud) {
  const Scene scene = load_scene(kPaper);
  RenderSettings rs;
  rs.hud_height = kHudNoteHeight;
  const Renderer renderer(scene, rs);
  const TickRecord r = test::synthetic_record(scene, 5);
  FrameInput in;
  in.a = &r;
  in.b = &r;
  cv::Mat with, without;
  renderer.draw(in, without);
  in.hud_note = "score: catches 1  time to catch 7.1 s";
  renderer.draw(in, with);
  // Below the legend (baseline 64) and above the world: rows 70..99.
  const cv::Rect band(0, 70, rs.width, 30);
  cv::Mat diff;
  cv::absdiff(with(band), without(band), diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(diff), 100);
  // Nothing else changes: the first two lines and the world are the same bytes.
  cv::Mat rest;
  cv::absdiff(with(cv::Rect(0, 0, rs.width, 70)), without(cv::Rect(0, 0, rs.width, 70)), rest);
  EXPECT_EQ(cv::countNonZero(rest.reshape(1)), 0);
  cv::absdiff(with(cv::Rect(0, 100, rs.width, rs.height - 100)), without(cv::Rect(0, 100, rs.width, rs.height - 100)), rest);
  EXPECT_EQ(cv::countNonZero(rest.reshape(1)), 0);
}

TEST(Play, WindowWithoutADisplayIsRefused) {
  // Saved and restored: the test must not leave the process without its display.
  const char* names[] = {"DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM"};
  std::vector<std::optional<std::string>> saved;
  for (const char* n : names) {
    const char* v = std::getenv(n);
    saved.push_back(v ? std::optional<std::string>(v) : std::nullopt);
    unsetenv(n);
  }
  test::ScratchDir dir;
  PlayOptions o = scripted(dir, "q\n");
  o.window = true;
  const Result r = play(o);
  for (std::size_t i = 0; i < saved.size(); ++i) {
    if (saved[i]) setenv(names[i], saved[i]->c_str(), 1);
  }
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_EQ(r.err.rfind("balloon play: --window: no display", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(dir.files(), std::vector<std::string>{"s.keys"});
}

}  // namespace
}  // namespace bc
