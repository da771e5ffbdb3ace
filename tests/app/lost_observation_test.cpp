// A sensor that loses the balloon, in the log and on screen: a lost observation is written as
// `observation: null` with `observation_lost` and read back; a log without the key (every log of a
// scene without dropout or occlusion) reads as before; the two must come together; the scene's
// header carries the keys only when set; the frame crosses out the observation's mark and the HUD
// says why it is missing; and a run of occluded.yaml replays frame for frame.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/recorder.hpp"
#include "app/renderer.hpp"
#include "app/sim/episode.hpp"
#include "app_test_util.hpp"
#include "engine/scene_loader.hpp"

namespace bc {
namespace {

std::string log_text(const RecordingHeader& h, const std::vector<TickRecord>& recs) {
  std::string s = header_line(h) + "\n";
  for (const TickRecord& r : recs) s += tick_line(r, h.particles) + "\n";
  EpisodeSummary sum;
  sum.scene = h.scene.name;
  sum.planner = "naive";
  sum.ticks = recs.back().tick;
  return s + summary_line(sum) + "\n";
}

std::vector<TickRecord> three_records(const Scene& scene) {
  std::vector<TickRecord> recs;
  for (int t = 0; t < 3; ++t) recs.push_back(test::synthetic_record(scene, t));
  recs[1].observation.setConstant(std::nan(""));
  recs[1].observation_lost = ObservationLoss::kDropout;
  recs[2].observation.setConstant(std::nan(""));
  recs[2].observation_lost = ObservationLoss::kOcclusion;
  return recs;
}

TEST(LostObservationLog, ALostObservationIsNullWithItsReasonAndReadsBack) {
  Scene scene = paper_scene();
  scene.observation_dropout = 0.3;
  scene.observation_occlusion = true;
  RecordingHeader h;
  h.scene = scene;
  h.planner = "naive";
  const std::vector<TickRecord> recs = three_records(scene);
  const auto j0 = nlohmann::json::parse(tick_line(recs[0], false));
  const auto j1 = nlohmann::json::parse(tick_line(recs[1], false));
  EXPECT_FALSE(j0.contains("observation_lost"));
  EXPECT_EQ(j0["observation"].size(), 4u);
  EXPECT_TRUE(j1["observation"].is_null());
  EXPECT_EQ(j1["observation_lost"], "dropout");
  EXPECT_EQ(nlohmann::json::parse(tick_line(recs[2], false))["observation_lost"], "occlusion");

  const Recording back = parse_log(log_text(h, recs), "t.jsonl");
  ASSERT_EQ(back.records.size(), 3u);
  EXPECT_EQ(back.records[0].observation_lost, ObservationLoss::kNone);
  EXPECT_EQ(back.records[0].observation, recs[0].observation);
  EXPECT_EQ(back.records[1].observation_lost, ObservationLoss::kDropout);
  EXPECT_TRUE(back.records[1].observation.array().isNaN().all());
  EXPECT_EQ(back.records[2].observation_lost, ObservationLoss::kOcclusion);
  // The scene comes back with its sensor, from the header's YAML.
  EXPECT_EQ(back.header.scene.observation_dropout, 0.3);
  EXPECT_TRUE(back.header.scene.observation_occlusion);
  const auto header = nlohmann::json::parse(header_line(h));
  EXPECT_EQ(header["scene"]["observation"]["dropout"], 0.3);
  EXPECT_EQ(header["scene"]["observation"]["occlusion"], true);
}

TEST(LostObservationLog, ALogWithoutTheKeyReadsAsBeforeAndTheHeaderHasNoSensorKeys) {
  RecordingHeader h;
  h.scene = paper_scene();
  std::vector<TickRecord> recs;
  for (int t = 0; t < 2; ++t) recs.push_back(test::synthetic_record(h.scene, t));
  const std::string text = log_text(h, recs);
  EXPECT_EQ(text.find("observation_lost"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(header_line(h))["scene"]["observation"].dump(), "{\"noise\":0.2}");
  const Recording back = parse_log(text, "t.jsonl");
  for (const TickRecord& r : back.records) EXPECT_EQ(r.observation_lost, ObservationLoss::kNone);
}

TEST(LostObservationLog, ObservationAndItsLossMustAgree) {
  RecordingHeader h;
  h.scene = paper_scene();
  const std::vector<TickRecord> recs = three_records(h.scene);
  const std::string good = log_text(h, recs);
  auto with_line = [&](int line, const std::function<void(nlohmann::ordered_json&)>& f) {
    std::vector<std::string> lines;
    std::size_t start = 0;
    for (std::size_t at; (at = good.find('\n', start)) != std::string::npos; start = at + 1)
      lines.push_back(good.substr(start, at - start));
    auto j = nlohmann::ordered_json::parse(lines[static_cast<std::size_t>(line - 1)]);
    f(j);
    lines[static_cast<std::size_t>(line - 1)] = j.dump();
    std::string text;
    for (const std::string& l : lines) text += l + "\n";
    try {
      parse_log(text, "t.jsonl");
      return std::string();
    } catch (const LogError& e) {
      return std::string(e.what());
    }
  };
  // Line 3 is tick 1 (lost to dropout).
  EXPECT_EQ(with_line(3, [](auto& j) { j["observation_lost"] = "fog"; }),
            "t.jsonl:3: observation_lost: 'fog' (expected dropout or occlusion)");
  EXPECT_EQ(with_line(3, [](auto& j) { j["observation"] = {1.0, 2.0, 0.0, 0.0}; }),
            "t.jsonl:3: observation: not null although observation_lost is given (expected null)");
  EXPECT_EQ(with_line(3, [](auto& j) { j.erase("observation_lost"); }),
            "t.jsonl:3: observation: wrong type: got null (expected an array of 4 numbers)");
}

// The frame of a tick whose observation was lost: no ring at the observation, a cross on the
// balloon in the observation's colour instead; the HUD says why.
TEST(LostObservationFrame, TheObservationsMarkIsCrossedOutOnTheBalloon) {
  const Scene scene = paper_scene();
  RenderSettings settings;
  Renderer renderer(scene, settings);
  TickRecord seen = test::synthetic_record(scene, 5);
  seen.observation = Vec4(1.5, 4.8, 0.0, 0.0);  // far from the balloon, on the floor
  TickRecord lost = seen;
  lost.observation.setConstant(std::nan(""));
  lost.observation_lost = ObservationLoss::kOcclusion;
  cv::Mat a, b;
  FrameInput in;
  in.a = &seen;
  renderer.draw(in, a);
  in.a = &lost;
  renderer.draw(in, b);
  // Pixels drawn dark (every channel below 80: the observation's black, antialiased) within
  // `half` m of a world point: the balloon's red, the floor and the other overlays are not.
  const Camera& cam = renderer.camera();
  auto dark = [&](const cv::Mat& img, const Vec2& w, double half) {
    const cv::Point2d lo = cam.to_pixel(w + Vec2(-half, half)), hi = cam.to_pixel(w + Vec2(half, -half));
    int n = 0;
    for (int y = static_cast<int>(lo.y); y <= static_cast<int>(hi.y); ++y)
      for (int x = static_cast<int>(lo.x); x <= static_cast<int>(hi.x); ++x) {
        const cv::Vec3b c = img.at<cv::Vec3b>(y, x);
        n += c[0] < 80 && c[1] < 80 && c[2] < 80;
      }
    return n;
  };
  const double mark = 0.6 * scene.balloon.radius;
  // On the balloon: the cross with the loss, nothing dark without.
  EXPECT_GT(dark(b, seen.balloon.head<2>(), mark), 10);
  EXPECT_EQ(dark(a, seen.balloon.head<2>(), mark), 0);
  // At the observation: its ring when seen, nothing when lost.
  EXPECT_GT(dark(a, seen.observation.head<2>(), 1.2 * mark), 10);
  EXPECT_EQ(dark(b, seen.observation.head<2>(), 1.2 * mark), 0);
  // The HUD's second line says it.
  const cv::Rect hud(0, 0, settings.width, settings.hud_height);
  EXPECT_GT(cv::norm(a(hud), b(hud), cv::NORM_L1), 0.0);
}

// A run with the losses replays frame for frame from its log alone.
TEST(LostObservationFrame, AnOccludedRunsLogRedrawsTheSameFrames) {
  const Scene scene = load_scene(std::string(BC_SOURCE_DIR) + "/assets/scenes/occluded.yaml");
  EpisodeOptions o;
  o.planner = "ekf-pf";
  o.seed = 30001;
  o.measure_time = false;
  RecordingHeader h;
  h.scene = scene;
  h.planner = o.planner;
  h.particles = true;  // the records keep the predictor's particles, which the frames draw
  std::vector<TickRecord> recs;
  run_episode(scene, o, [&](const TickRecord& r) { recs.push_back(r); });
  // What the header says of the episode, as `balloon run` writes it (the HUD shows phi told).
  h.seed = o.seed;
  h.phi_told = recs.front().phi_told;
  h.phi_true = recs.front().phi_true;
  int lost = 0;
  for (const TickRecord& r : recs) lost += r.observation_lost != ObservationLoss::kNone;
  EXPECT_GT(lost, 10);
  const Recording back = parse_log(log_text(h, recs), "t.jsonl");
  ASSERT_EQ(back.records.size(), recs.size());
  const Renderer renderer(scene);
  cv::Mat a, b;
  for (std::size_t k = 0; k < recs.size(); ++k) {
    EXPECT_EQ(back.records[k].observation_lost, recs[k].observation_lost) << "tick " << k;
    FrameInput in;
    in.a = &recs[k];
    renderer.draw(in, a);
    in.a = &back.records[k];
    renderer.draw(in, b);
    ASSERT_EQ(cv::norm(a, b, cv::NORM_L1), 0.0) << "tick " << k;
  }
}

}  // namespace
}  // namespace bc
