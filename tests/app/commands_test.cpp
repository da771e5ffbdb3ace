// The subcommands as functions: bad input exits 2 with one line and leaves no file behind; a run
// writes a log, a video and PNGs under their final names only; a replay renders the run's frames
// byte for byte; SIGINT mid-run leaves a complete log and a playable video and exits 130.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "app/commands.hpp"
#include "app/recorder.hpp"
#include "app_test_util.hpp"
#include "engine/scene_loader.hpp"
#include "planning/planners/registry.hpp"

namespace bc {
namespace {

namespace fs = std::filesystem;

// The paper scene cut to `ticks` ticks, written as a scene file.
std::string short_scene(const test::ScratchDir& dir, int ticks, const std::string& name = "short.yaml") {
  Scene s = paper_scene();
  s.name = "short";
  s.duration = ticks * s.dt;
  const std::string path = dir / name;
  std::ofstream(path) << scene_to_yaml(s);
  return path;
}

int count_lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

int decoded_frames(const std::string& path) {
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  if (!cap.isOpened()) return -1;
  int n = 0;
  for (cv::Mat f; cap.read(f);) ++n;
  return n;
}

struct Result {
  int code;
  std::string out, err;
};

Result run(const RunOptions& o) {
  std::ostringstream out, err;
  const int code = run_command(o, out, err);
  return {code, out.str(), err.str()};
}

RunOptions small_run(const std::string& scene, const std::string& planner = "naive") {
  RunOptions o;
  o.scene = scene;
  o.planner = planner;
  o.seed = 3;
  o.quiet = true;
  o.render.width = 200;
  o.render.height = 200;
  return o;
}

TEST(SceneCheck, PrintsOneOkLineOrTheLoadersError) {
  test::ScratchDir dir;
  const std::string good = short_scene(dir, 10);
  std::ostringstream out, err;
  EXPECT_EQ(scene_check_command(good, out, err), kExitOk);
  EXPECT_EQ(out.str().rfind("OK " + good + ": scene 'short'", 0), 0u) << out.str();
  EXPECT_EQ(count_lines(out.str()), 1);
  std::ofstream(dir / "bad.yaml") << "name: x\ndt: [1\n";
  std::ostringstream out2, err2;
  EXPECT_EQ(scene_check_command(dir / "bad.yaml", out2, err2), kExitBadInput);
  EXPECT_EQ(count_lines(err2.str()), 1);
  EXPECT_EQ(err2.str().rfind(dir / "bad.yaml:", 0), 0u) << err2.str();
}

// Regression (found by fuzz_scene): a scene whose wind is too strong for Box2D's floats ran on with
// a non-finite balloon. The run now stops with one line, exit 1, and keeps none of its outputs.
TEST(Run, ASceneWhoseDynamicsDivergeFailsWithOneLineAndLeavesNoFile) {
  test::ScratchDir dir;
  Scene s = paper_scene();
  s.name = "storm";
  s.duration = 5 * s.dt;
  s.wind.phi = -1.2e44;  // finite, but the force on the balloon overflows a float
  std::ofstream(dir / "storm.yaml") << scene_to_yaml(s);
  RunOptions o = small_run(dir / "storm.yaml");
  o.render.video = dir / "out.mp4";
  o.log = dir / "out.jsonl";
  const Result r = run(o);
  EXPECT_EQ(r.code, kExitFailure);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("tick 1: the balloon's state is no longer finite"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  // Only the scene is left: no output under its final name or a temporary one.
  EXPECT_EQ(dir.files(), std::vector<std::string>{"storm.yaml"});
}

TEST(Run, BadInputExitsTwoWithOneLineAndLeavesNoFile) {
  test::ScratchDir dir;
  const std::string scene = short_scene(dir, 5);
  const auto before = dir.files();
  auto with_outputs = [&](RunOptions o) {
    o.render.video = dir / "out.mp4";
    o.log = dir / "out.jsonl";
    o.render.png_dir = dir / "png";
    return o;
  };

  // A bad scene.
  std::ofstream(dir / "bad.yaml") << "name: x\ndt: -1\n";
  Result r = run(with_outputs(small_run(dir / "bad.yaml")));
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_EQ(r.out, "");

  // An unknown planner: the message lists every valid name.
  r = run(with_outputs(small_run(scene, "magic")));
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("magic"), std::string::npos);
  for (const std::string& n : planner_names()) EXPECT_NE(r.err.find(n), std::string::npos) << n << ": " << r.err;

  // Unwritable outputs: a directory that does not exist (the tests may run as root, for whom
  // permissions do not stop writing).
  RunOptions o = small_run(scene);
  o.render.video = dir / "no/such/dir/out.mp4";
  r = run(o);
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  o = small_run(scene);
  o.log = dir / "no/such/dir/out.jsonl";
  o.render.video = dir / "fine.mp4";
  r = run(o);
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  o = small_run(scene);
  o.render.png_dir = dir / "no/such/png";
  r = run(o);
  EXPECT_EQ(r.code, kExitBadInput);
  // The video must be an MP4.
  o = small_run(scene);
  o.render.video = dir / "out.avi";
  r = run(o);
  EXPECT_EQ(r.code, kExitBadInput);

  std::vector<std::string> after_all = before;
  after_all.push_back("bad.yaml");
  std::sort(after_all.begin(), after_all.end());
  EXPECT_EQ(dir.files(), after_all);

  // An existing output without --force: refused before the run, the file untouched.
  std::ofstream(dir / "out.jsonl") << "precious\n";
  o = small_run(scene);
  o.log = dir / "out.jsonl";
  o.render.video = dir / "new.mp4";
  r = run(o);
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "new.mp4"));
  std::ifstream in(dir / "out.jsonl");
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "precious\n");
}

TEST(Run, WritesTheLogVideoAndPngsUnderTheirFinalNamesOnly) {
  test::ScratchDir dir;
  const int T = 8;
  RunOptions o = small_run(short_scene(dir, T), "ekf-pf");
  o.log = dir / "run.jsonl";
  o.render.video = dir / "run.mp4";
  o.render.png_dir = dir / "png";
  o.render.png_every = 3;
  o.particles = true;
  o.json = true;
  const Result r = run(o);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(dir.files(), (std::vector<std::string>{"png", "png/tick-0000.png", "png/tick-0003.png",
                                                   "png/tick-0006.png", "png/tick-0008.png", "run.jsonl", "run.mp4",
                                                   "short.yaml"}));
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["scene"], "short");
  EXPECT_EQ(j["planner"], "ekf-pf");
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["ticks"], T);
  EXPECT_EQ(j["video"]["frames"], T * 3 + 1);

  const Recording rec = read_log(o.log);
  ASSERT_EQ(rec.records.size(), static_cast<std::size_t>(T + 1));  // ticks 0..T, the last the final state
  EXPECT_EQ(rec.records.back().tick, T);
  EXPECT_EQ(rec.summary.ticks, T);
  EXPECT_FALSE(rec.summary.interrupted);
  EXPECT_TRUE(rec.records[2].has_estimate);
  EXPECT_FALSE(rec.records[2].particles.empty());
  EXPECT_EQ(decoded_frames(o.render.video), T * 3 + 1);
}

TEST(Replay, RendersTheRunsFramesByteForByte) {
  test::ScratchDir dir;
  std::vector<cv::Mat> ran, replayed;
  std::vector<std::tuple<int, int, bool>> ran_ids, replayed_ids;
  RunOptions o = small_run(short_scene(dir, 6), "ekf-pf");
  o.log = dir / "run.jsonl";
  o.particles = true;  // so that the log holds everything drawn
  o.render.on_frame = [&](const cv::Mat& f, int tick, int sub, bool final) {
    ran.push_back(f.clone());
    ran_ids.emplace_back(tick, sub, final);
  };
  ASSERT_EQ(run(o).code, kExitOk);

  ReplayOptions p;
  p.log = o.log;
  p.quiet = true;
  p.render = o.render;
  p.render.png_dir = dir / "png";
  p.render.on_frame = [&](const cv::Mat& f, int tick, int sub, bool final) {
    replayed.push_back(f.clone());
    replayed_ids.emplace_back(tick, sub, final);
  };
  std::ostringstream out, err;
  ASSERT_EQ(replay_command(p, out, err), kExitOk) << err.str();
  ASSERT_EQ(ran.size(), 6u * 3 + 1);
  ASSERT_EQ(replayed.size(), ran.size());
  EXPECT_EQ(replayed_ids, ran_ids);
  for (std::size_t i = 0; i < ran.size(); ++i) {
    ASSERT_EQ(ran[i].size(), replayed[i].size());
    EXPECT_EQ(cv::norm(ran[i], replayed[i], cv::NORM_INF), 0.0) << "frame " << i;
  }
  EXPECT_TRUE(fs::exists(dir / "png/tick-0006.png"));
  // The replay's summary line is the run's.
  const Recording rec = read_log(o.log);
  EXPECT_EQ(out.str(), summary_text(rec.summary, "") + "\n");

  // A bad log: exit 2, one line, no output file.
  std::ofstream(dir / "bad.jsonl") << "{\"type\":\"header\"}\n";
  p.log = dir / "bad.jsonl";
  p.render.video = dir / "bad.mp4";
  p.render.png_dir.clear();
  std::ostringstream out2, err2;
  EXPECT_EQ(replay_command(p, out2, err2), kExitBadInput);
  EXPECT_EQ(count_lines(err2.str()), 1) << err2.str();
  EXPECT_EQ(err2.str().rfind(dir / "bad.jsonl:1: ", 0), 0u) << err2.str();
  EXPECT_FALSE(fs::exists(dir / "bad.mp4"));
}

TEST(Run, SigintMidRunLeavesACompleteLogAndAPlayableVideo) {
  test::ScratchDir dir;
  RunOptions o = small_run(short_scene(dir, 20));
  o.log = dir / "run.jsonl";
  o.render.video = dir / "run.mp4";
  // The real handler: raise() runs it synchronously at the end of tick 4's record.
  o.on_tick = [](const TickRecord& r) {
    if (r.tick == 4) ::raise(SIGINT);
  };
  const Result r = run(o);
  EXPECT_EQ(r.code, kExitInterrupted) << r.err;
  EXPECT_NE(r.out.find("interrupted=true"), std::string::npos) << r.out;
  EXPECT_EQ(dir.files(), (std::vector<std::string>{"run.jsonl", "run.mp4", "short.yaml"}));
  const Recording rec = read_log(o.log);
  // Ticks 0..4 were run; the final record shows state 5.
  ASSERT_EQ(rec.records.size(), 6u);
  EXPECT_EQ(rec.records.back().tick, 5);
  EXPECT_TRUE(rec.summary.interrupted);
  EXPECT_EQ(rec.summary.ticks, 5);
  EXPECT_EQ(decoded_frames(o.render.video), 5 * 3 + 1);
  // The handler is gone again: the flag is left set, but the next run clears it.
  RunOptions again = small_run(short_scene(dir, 3, "s3.yaml"));
  EXPECT_EQ(run(again).code, kExitOk);
}

}  // namespace
}  // namespace bc
