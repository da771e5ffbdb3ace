// The app's front ends on a differential base: the arrows drive it forward and turn it, the
// renderer draws its heading (found by colour at the camera projection of a spoke along it), the log
// carries its 9-entry state and says the drive, and a log of a differential episode replays frame
// for frame.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/frame_outputs.hpp"
#include "app/keys.hpp"
#include "app/recorder.hpp"
#include "app/renderer.hpp"
#include "app/sim/episode.hpp"
#include "app_test_util.hpp"
#include "planning/model/differential_arm.hpp"

namespace bc {
namespace {

constexpr double kPi = 3.14159265358979323846;

Scene differential_paper() {
  Scene s = paper_scene();
  s.robot.drive = Drive::kDifferential;
  s.robot.max_turn_accel = 5.0;
  return s;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(DifferentialKeys, UpAndDownDriveAlongTheHeadingLeftAndRightTurn) {
  const RobotParams p = differential_paper().robot;  // 2 m/s^2 forward, 5 rad/s^2 turning, 6 per joint
  EXPECT_EQ(*motion_command("up", p), Vec4(2, 0, 0, 0));
  EXPECT_EQ(*motion_command("down", p), Vec4(-2, 0, 0, 0));
  EXPECT_EQ(*motion_command("left", p), Vec4(0, 5, 0, 0));  // counterclockwise
  EXPECT_EQ(*motion_command("right", p), Vec4(0, -5, 0, 0));
  EXPECT_EQ(*motion_command("a", p), Vec4(0, 0, 6, 0));
  EXPECT_EQ(*motion_command("s", p), Vec4(0, 0, 0, -6));
  EXPECT_FALSE(motion_command("p", p));
  EXPECT_EQ(motion_name("up", Drive::kDifferential), "forward +");
  EXPECT_EQ(motion_name("down", Drive::kDifferential), "forward -");
  EXPECT_EQ(motion_name("left", Drive::kDifferential), "turn +");
  EXPECT_EQ(motion_name("right", Drive::kDifferential), "turn -");
  EXPECT_EQ(motion_name("w", Drive::kDifferential), "joint2 +");
  // The holonomic base keeps its axes.
  EXPECT_EQ(motion_name("left", Drive::kHolonomic), "base -x");
  EXPECT_EQ(*motion_command("left", paper_scene().robot), Vec4(-2, 0, 0, 0));
}

// ---------------------------------------------------------------------------------------------
// Renderer

cv::Vec3b px(const cv::Mat& img, const cv::Point2d& p) {
  return img.at<cv::Vec3b>(static_cast<int>(std::floor(p.y)), static_cast<int>(std::floor(p.x)));
}
bool is(const cv::Vec3b& p, const cv::Scalar& c) { return p[0] == c[0] && p[1] == c[1] && p[2] == c[2]; }

// The camera by hand (renderer_test.cpp): 116 px/m, column 52 + 116 x, row 788 - 116 y.
cv::Point2d pixel(const Vec2& p) { return {52.0 + 116.0 * p.x(), 788.0 - 116.0 * p.y()}; }

// A record of the differential robot at base (3, 3) with the given heading; link 1 at a right angle
// left of the heading, so that the arm stays clear of the spoke and of the opposite side.
TickRecord record_facing(const Scene& scene, double heading) {
  TickRecord r = test::synthetic_record(scene, 3);
  DifferentialArm::State x = DifferentialArm::State::Zero();
  x.head<2>() = Vec2(3.0, 3.0);
  x[dx::kHeading] = heading;
  x[dx::kTheta1] = kPi / 2;
  x[dx::kTheta2] = 0.5;
  r.robot = x;
  r.ee = DifferentialArm(scene.robot, scene.dt).end_effector(x);
  return r;
}

TEST(DifferentialRenderer, DrawsTheHeadingAsASpokeFromTheCentreToTheRim) {
  const Scene scene = differential_paper();
  const Renderer renderer(scene);
  const double r = scene.robot.base_radius;
  const Vec2 centre(3.0, 3.0);
  for (const double heading : {0.0, kPi / 2, 2.5, -2.0}) {
    SCOPED_TRACE(heading);
    const TickRecord rec = record_facing(scene, heading);
    cv::Mat img;
    renderer.draw({&rec, nullptr, 0.0, std::nullopt, ""}, img);
    const Vec2 ahead(std::cos(heading), std::sin(heading));
    const Vec2 side(-ahead.y(), ahead.x());
    // On the spoke, a third and two thirds of the way out: the edge colour.
    for (const double k : {0.35, 0.65}) {
      EXPECT_TRUE(is(px(img, pixel(centre + k * r * ahead)), colors::kRobotEdge)) << "at " << k << " r";
    }
    // Behind the centre and to its right: the base's own colour, no spoke.
    EXPECT_TRUE(is(px(img, pixel(centre - 0.5 * r * ahead)), colors::kRobotBase));
    EXPECT_TRUE(is(px(img, pixel(centre - 0.5 * r * side)), colors::kRobotBase));
  }
  // Halfway between a tick facing 0 and one facing pi / 2 (a sub-frame), the spoke points at pi / 4.
  const TickRecord a = record_facing(scene, 0.0), b = record_facing(scene, kPi / 2);
  cv::Mat img;
  renderer.draw({&a, &b, 0.5, std::nullopt, ""}, img);
  const Vec2 diagonal(std::sqrt(0.5), std::sqrt(0.5));
  EXPECT_TRUE(is(px(img, pixel(centre + 0.6 * r * diagonal)), colors::kRobotEdge));
  EXPECT_TRUE(is(px(img, pixel(centre + 0.6 * r * Vec2(1.0, 0.0))), colors::kRobotBase));
}

TEST(DifferentialRenderer, AHolonomicBaseHasNoSpoke) {
  const Scene scene = paper_scene();
  TickRecord rec = test::synthetic_record(scene, 3);
  Vec8 x = Vec8::Zero();
  x.head<2>() = Vec2(3.0, 3.0);
  x[rx::kTheta1] = kPi / 2;
  rec.robot = x;
  cv::Mat img;
  Renderer(scene).draw({&rec, nullptr, 0.0, std::nullopt, ""}, img);
  EXPECT_TRUE(is(px(img, pixel(Vec2(3.0 + 0.6 * 0.25, 3.0))), colors::kRobotBase));
}

// ---------------------------------------------------------------------------------------------
// Log and replay

// A differential episode of `planner`, its log written as `balloon run --log` writes it.
std::vector<TickRecord> run_and_log(const Scene& scene, const std::string& planner, const std::string& log) {
  EpisodeOptions o;
  o.planner = planner;
  o.seed = 2;
  o.measure_time = false;
  o.keep_particles = false;
  Episode episode(scene, o);
  RecordingHeader h;
  h.scene = scene;
  h.planner = planner;
  h.seed = o.seed;
  h.phi_told = episode.world().phi_told();
  h.phi_true = episode.world().phi_true();
  LogWriter w(log, h);
  std::vector<TickRecord> records;
  while (!episode.done()) records.push_back(episode.step());
  records.push_back(episode.final_record());
  for (const TickRecord& r : records) w.write(r);
  w.write_summary(episode.summary());
  w.close();
  return records;
}

TEST(DifferentialLog, CarriesTheNineStatesAndSaysTheDrive) {
  test::ScratchDir dir;
  const Scene scene = differential_paper();
  const std::vector<TickRecord> live = run_and_log(scene, "ekf-pf", dir / "d.jsonl");
  const std::string text = slurp(dir / "d.jsonl");
  std::istringstream lines(text);
  std::string header, first_tick;
  std::getline(lines, header);
  std::getline(lines, first_tick);
  const auto h = nlohmann::json::parse(header);
  EXPECT_EQ(h["drive"], "differential");
  EXPECT_EQ(h["scene"]["robot"]["drive"], "differential");
  EXPECT_EQ(h["scene"]["robot"]["heading"], 0.0);
  EXPECT_EQ(h["scene"]["robot"]["max_turn_accel"], 5.0);
  EXPECT_EQ(nlohmann::json::parse(first_tick)["robot"].size(), 9u);

  const Recording back = read_log(dir / "d.jsonl");
  EXPECT_EQ(back.header.scene.robot.drive, Drive::kDifferential);
  ASSERT_EQ(back.records.size(), live.size());
  for (std::size_t i = 0; i < live.size(); ++i) {
    ASSERT_EQ(back.records[i].robot.size(), 9) << i;
    EXPECT_EQ(back.records[i].robot, live[i].robot) << i;  // bit for bit: shortest round-trip doubles
  }

  // A holonomic header says nothing of a drive; its robot has 8 numbers.
  RecordingHeader holonomic;
  holonomic.scene = paper_scene();
  EXPECT_EQ(header_line(holonomic).find("drive"), std::string::npos);
  EXPECT_EQ(header_line(holonomic).find("heading"), std::string::npos);
  EXPECT_EQ(header_line(holonomic).find("max_turn_accel"), std::string::npos);
}

std::string parse_error(const std::string& text) {
  try {
    parse_log(text, "d.jsonl");
    return "";
  } catch (const LogError& e) {
    return e.what();
  }
}

TEST(DifferentialLog, ARobotOfTheOtherDrivesSizeOrAnUnknownDriveIsRefused) {
  test::ScratchDir dir;
  run_and_log(differential_paper(), "naive", dir / "d.jsonl");
  std::vector<std::string> lines;
  {
    std::istringstream in(slurp(dir / "d.jsonl"));
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  auto edited = [&](std::size_t line, const std::function<void(nlohmann::ordered_json&)>& f) {
    std::string out;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (i + 1 == line) {
        auto j = nlohmann::ordered_json::parse(lines[i]);
        f(j);
        out += j.dump() + "\n";
      } else {
        out += lines[i] + "\n";
      }
    }
    return parse_error(out);
  };
  ASSERT_EQ(edited(0, [](auto&) {}), "");
  EXPECT_EQ(edited(3, [](auto& j) { j["robot"].erase(8); }),
            "d.jsonl:3: robot: wrong type: got an array of 8 (expected an array of 9 numbers)");
  EXPECT_EQ(edited(1, [](auto& j) { j["drive"] = "sideways"; }),
            "d.jsonl:1: drive: 'sideways' (expected differential, or no key for a holonomic base)");
  // The header's drive repeats the scene's (scene_yaml): the two must agree.
  EXPECT_EQ(edited(1, [](auto& j) { j.erase("drive"); }),
            "d.jsonl:1: drive: missing key (the scene's robot.drive is differential)");
}

TEST(DifferentialReplay, ALogOfADifferentialEpisodeReplaysFrameForFrame) {
  test::ScratchDir dir;
  const Scene scene = differential_paper();
  const std::vector<TickRecord> live = run_and_log(scene, "oracle", dir / "d.jsonl");
  // The run's frames, as `balloon run --png` writes them.
  RenderOptions ro;
  ro.png_dir = dir / "run";
  ro.png_every = 20;
  {
    FrameOutputs frames(scene, ro);
    for (const TickRecord& r : live) frames.push(r);
    frames.finish();
    frames.commit();
  }
  const test::CliResult res = test::cli({"replay", dir / "d.jsonl", "--png", dir / "replay", "--png-every", "20", "--quiet"});
  ASSERT_EQ(res.code, 0) << res.err;
  int compared = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "run")) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(slurp(e.path().string()), slurp(dir / ("replay/" + name))) << name;
    ++compared;
  }
  EXPECT_EQ(compared, 5);  // ticks 0, 20, 40, 60 and the final frame at 80
}

}  // namespace
}  // namespace bc
