// The scene loader: the shipped scenes load to the values written in issue 2, the writer
// round-trips, and every class of bad input is one SceneError line naming the right line, column
// and field. Bad inputs are the paper scene with one edit, so each expected position is read off
// assets/scenes/paper.yaml by hand (line numbers in the comments).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/scene.hpp"
#include "engine/scene_loader.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

const std::string kScenes = std::string(BC_SOURCE_DIR) + "/assets/scenes/";

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string& paper_text() {
  static const std::string text = read_file(kScenes + "paper.yaml");
  return text;
}

// paper-differential.yaml: paper.yaml whose robot block has three lines more (drive on line 22,
// heading on 24, max_turn_accel on 29) and every later line two further down (observation: 35).
const std::string& differential_text() {
  static const std::string text = read_file(kScenes + "paper-differential.yaml");
  return text;
}

// `text` with the first occurrence of `from` replaced; fails the test if `from` is absent.
std::string with(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "no '" << from << "' in:\n" << text;
    return text;
  }
  return text.replace(at, from.size(), to);
}

std::string paper_with(const std::string& from, const std::string& to) {
  return with(paper_text(), from, to);
}

std::string differential_with(const std::string& from, const std::string& to) {
  return with(differential_text(), from, to);
}

// The SceneError that parsing `text` must raise (a default one, after a failure, if none).
SceneError error_of(const std::string& text) {
  try {
    parse_scene(text, "t.yaml");
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a SceneError: " << e.what();
    return SceneError("", -1, -1, "", "");
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return SceneError("", -1, -1, "", "");
}

// Position and field of the error, and a phrase its message must hold.
void expect_error(const std::string& text, int line, int column, const std::string& field,
                  const std::string& phrase) {
  const SceneError e = error_of(text);
  EXPECT_EQ(e.line, line) << e.what();
  EXPECT_EQ(e.column, column) << e.what();
  EXPECT_EQ(e.field, field) << e.what();
  EXPECT_NE(std::string(e.what()).find(phrase), std::string::npos)
      << "'" << phrase << "' not in: " << e.what();
  EXPECT_EQ(std::string(e.what()).rfind("t.yaml", 0), 0u) << e.what();
}

void expect_same_scene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.duration, b.duration);
  EXPECT_EQ(a.world_size, b.world_size);
  EXPECT_EQ(a.wind.center, b.wind.center);
  EXPECT_EQ(a.wind.phi, b.wind.phi);
  EXPECT_EQ(a.wind.phi_noise, b.wind.phi_noise);
  EXPECT_EQ(a.wind.w_circular, b.wind.w_circular);
  EXPECT_EQ(a.wind.w_central, b.wind.w_central);
  EXPECT_EQ(a.wind.w_obstacles, b.wind.w_obstacles);
  EXPECT_EQ(a.wind.friction, b.wind.friction);
  EXPECT_EQ(a.wind.friction_law, b.wind.friction_law);
  EXPECT_EQ(a.wind.turbulence, b.wind.turbulence);
  EXPECT_EQ(a.wind.softening, b.wind.softening);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    EXPECT_EQ(a.obstacles[i].center, b.obstacles[i].center) << i;
    EXPECT_EQ(a.obstacles[i].size, b.obstacles[i].size) << i;
  }
  EXPECT_EQ(a.robot.base, b.robot.base);
  EXPECT_EQ(a.robot.joints, b.robot.joints);
  EXPECT_EQ(a.robot.base_radius, b.robot.base_radius);
  EXPECT_EQ(a.robot.links, b.robot.links);
  EXPECT_EQ(a.robot.max_base_accel, b.robot.max_base_accel);
  EXPECT_EQ(a.robot.max_joint_accel, b.robot.max_joint_accel);
  EXPECT_EQ(a.robot.gripper, b.robot.gripper);
  EXPECT_EQ(a.robot.drive, b.robot.drive);
  EXPECT_EQ(a.robot.heading, b.robot.heading);
  EXPECT_EQ(a.robot.max_turn_accel, b.robot.max_turn_accel);
  EXPECT_EQ(a.balloon.radius, b.balloon.radius);
  ASSERT_EQ(a.balloon.start.has_value(), b.balloon.start.has_value());
  if (a.balloon.start) {
    EXPECT_EQ(*a.balloon.start, *b.balloon.start);
  }
  EXPECT_EQ(a.balloon.restitution, b.balloon.restitution);
  EXPECT_EQ(a.observation_noise, b.observation_noise);
  EXPECT_EQ(a.measures, b.measures);
  EXPECT_EQ(a.observation_dropout, b.observation_dropout);
  EXPECT_EQ(a.observation_occlusion, b.observation_occlusion);
  EXPECT_EQ(a.catch_radius, b.catch_radius);
  EXPECT_EQ(a.contacts.base_obstacle, b.contacts.base_obstacle);
  EXPECT_EQ(a.contacts.base_wall, b.contacts.base_wall);
  EXPECT_EQ(a.contacts.base_balloon, b.contacts.base_balloon);
  EXPECT_EQ(a.contacts.link_balloon, b.contacts.link_balloon);
  EXPECT_EQ(a.contacts.balloon_obstacle, b.contacts.balloon_obstacle);
  EXPECT_EQ(a.contacts.balloon_wall, b.contacts.balloon_wall);
}

// ---------------------------------------------------------------------------------------------
// The shipped scenes

TEST(SceneLoader, PaperFileHoldsTheValuesOfTheIssueBlock) {
  const Scene s = load_scene(kScenes + "paper.yaml");
  EXPECT_EQ(s.name, "paper");
  EXPECT_EQ(s.source, kScenes + "paper.yaml");
  EXPECT_EQ(s.dt, 0.1);
  EXPECT_EQ(s.duration, 8.0);
  EXPECT_EQ(s.ticks(), 80);
  EXPECT_EQ(s.world_size, Vec2(6.0, 6.0));
  EXPECT_EQ(s.wind.center, Vec2(3.0, 3.0));
  EXPECT_EQ(s.wind.phi, -1.0);
  EXPECT_EQ(s.wind.phi_noise, 0.2);
  EXPECT_EQ(s.wind.w_circular, 1.0);
  EXPECT_EQ(s.wind.w_central, 1.2);
  EXPECT_EQ(s.wind.w_obstacles, 1.2);
  EXPECT_EQ(s.wind.friction, 0.3);
  EXPECT_EQ(s.wind.friction_law, FrictionLaw::kPaper);
  EXPECT_EQ(s.wind.turbulence, 0.0);
  EXPECT_EQ(s.wind.softening, 1.0e-4);
  const Vec2 centers[4] = {Vec2(2.0, 2.0), Vec2(4.0, 2.0), Vec2(2.0, 4.0), Vec2(4.0, 4.0)};
  ASSERT_EQ(s.obstacles.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(s.obstacles[i].center, centers[i]) << i;
    EXPECT_EQ(s.obstacles[i].size, Vec2(0.4, 0.4)) << i;
  }
  EXPECT_EQ(s.robot.base, Vec2(0.5, 0.5));
  EXPECT_EQ(s.robot.joints, Vec2(0.785398, 2.8));
  EXPECT_EQ(s.robot.base_radius, 0.25);
  EXPECT_EQ(s.robot.links, Vec2(0.5, 0.5));
  EXPECT_EQ(s.robot.max_base_accel, 2.0);
  EXPECT_EQ(s.robot.max_joint_accel, 6.0);
  EXPECT_EQ(s.robot.gripper, 0.2);
  // No drive key: the paper's holonomic base (its heading and turning limit keep their defaults,
  // unused), sensing the full state.
  EXPECT_EQ(s.robot.drive, Drive::kHolonomic);
  EXPECT_EQ(s.robot.heading, 0.0);
  EXPECT_EQ(s.robot.max_turn_accel, 6.0);
  EXPECT_EQ(s.measures, Measurement::kState);
  EXPECT_EQ(s.balloon.radius, 0.125);
  EXPECT_FALSE(s.balloon.start.has_value());  // `random`
  EXPECT_EQ(s.balloon.restitution, 0.5);
  EXPECT_EQ(s.observation_noise, 0.2);
  // The paper's sensor sees the balloon every tick.
  EXPECT_EQ(s.observation_dropout, 0.0);
  EXPECT_FALSE(s.observation_occlusion);
  EXPECT_EQ(s.catch_radius, 0.3);
  // No `contacts` key: every pair collides.
  EXPECT_TRUE(s.contacts.base_obstacle && s.contacts.base_wall && s.contacts.base_balloon &&
              s.contacts.link_balloon && s.contacts.balloon_obstacle && s.contacts.balloon_wall);
}

TEST(SceneLoader, PaperFileEqualsThePaperSceneBuiltInCode) {
  expect_same_scene(load_scene(kScenes + "paper.yaml"), paper_scene());
}

TEST(SceneLoader, GustyIsThePaperSceneWithTurbulence) {
  const Scene g = load_scene(kScenes + "gusty.yaml");
  EXPECT_EQ(g.name, "gusty");
  EXPECT_EQ(g.wind.turbulence, 0.8);
  Scene expected = paper_scene();
  expected.name = "gusty";
  expected.wind.turbulence = 0.8;
  expect_same_scene(g, expected);
}

// The two scenes of the differential robot's acceptance runs (issue 18): each twin is its
// holonomic scene with only the drive, heading 0 and turning limit 6 rad/s^2 changed.
TEST(SceneLoader, DifferentialTwinsArePaperAndGustyWithADifferentialBase) {
  Scene paper = paper_scene();
  paper.name = "paper-differential";
  paper.robot.drive = Drive::kDifferential;
  paper.robot.heading = 0.0;
  paper.robot.max_turn_accel = 6.0;
  const Scene p = load_scene(kScenes + "paper-differential.yaml");
  EXPECT_EQ(p.robot.drive, Drive::kDifferential);
  expect_same_scene(p, paper);

  Scene gusty = paper;
  gusty.name = "gusty-differential";
  gusty.wind.turbulence = 0.8;
  const Scene g = load_scene(kScenes + "gusty-differential.yaml");
  EXPECT_EQ(g.robot.drive, Drive::kDifferential);
  expect_same_scene(g, gusty);
}

TEST(SceneLoader, EveryShippedSceneLoads) {
  for (const char* name : {"paper.yaml", "gusty.yaml", "open.yaml", "paper-differential.yaml",
                           "gusty-differential.yaml"}) {
    EXPECT_NO_THROW(load_scene(kScenes + name)) << name;
  }
}

TEST(SceneLoader, WindowsLineEndingsAndAByteOrderMarkAreAccepted) {
  std::string crlf;
  for (const char c : paper_text()) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  expect_same_scene(parse_scene("\xef\xbb\xbf" + crlf, "t.yaml"), paper_scene());
  // Positions still count lines by LF: line 2 is `dt: ...`.
  std::string bad = crlf;
  bad.replace(bad.find("dt: 0.1 "), 8, "dt: -1.0");
  expect_error(bad, 2, 5, "dt", "out of range");
}

TEST(SceneLoader, OnlyTheRequiredKeysGiveThePaperDefaults) {
  const Scene s = parse_scene(
      "name: tiny\ndt: 0.05\nduration: 2\nworld: {size: [4, 5]}\nobstacles: []\n", "t.yaml");
  EXPECT_EQ(s.name, "tiny");
  EXPECT_EQ(s.ticks(), 40);
  EXPECT_EQ(s.world_size, Vec2(4.0, 5.0));
  EXPECT_TRUE(s.obstacles.empty());
  // The wind's centre defaults to the world's centre (the paper's [3, 3] in its 6 m world).
  EXPECT_EQ(s.wind.center, Vec2(2.0, 2.5));
  Scene expected = paper_scene();
  expected.name = "tiny";
  expected.dt = 0.05;
  expected.duration = 2.0;
  expected.world_size = Vec2(4.0, 5.0);
  expected.wind.center = Vec2(2.0, 2.5);
  expected.obstacles.clear();
  expect_same_scene(s, expected);
}

TEST(SceneLoader, OptionalKeysAreRead) {
  std::string t = paper_with("start: random", "start: [1.0, 5.0, -0.25, 0.5]");
  t.replace(t.find("friction_law: paper"), 19, "friction_law: quadratic");
  t += "contacts: {base_wall: false, balloon_obstacle: False, link_balloon: true}\n";
  const Scene s = parse_scene(t, "t.yaml");
  ASSERT_TRUE(s.balloon.start.has_value());
  EXPECT_EQ(*s.balloon.start, Vec4(1.0, 5.0, -0.25, 0.5));
  EXPECT_EQ(s.wind.friction_law, FrictionLaw::kQuadratic);
  EXPECT_FALSE(s.contacts.base_wall);
  EXPECT_FALSE(s.contacts.balloon_obstacle);
  EXPECT_TRUE(s.contacts.link_balloon);
  EXPECT_TRUE(s.contacts.base_obstacle);
  EXPECT_TRUE(s.contacts.balloon_wall);
  EXPECT_TRUE(s.contacts.base_balloon);
}

TEST(SceneLoader, DriveHeadingTurningLimitAndMeasurementAreRead) {
  const Scene d = parse_scene(differential_with("heading: 0.0", "heading: -2.5"), "t.yaml");
  EXPECT_EQ(d.robot.drive, Drive::kDifferential);
  EXPECT_EQ(d.robot.heading, -2.5);
  EXPECT_EQ(
      parse_scene(differential_with("max_turn_accel: 6.0", "max_turn_accel: 3.25"), "t.yaml")
          .robot.max_turn_accel,
      3.25);
  // A differential base without the two keys takes their defaults, 0 rad and 6 rad/s^2.
  const Scene bare = parse_scene(paper_with("robot:\n", "robot:\n  drive: differential\n"), "t");
  EXPECT_EQ(bare.robot.drive, Drive::kDifferential);
  EXPECT_EQ(bare.robot.heading, 0.0);
  EXPECT_EQ(bare.robot.max_turn_accel, 6.0);
  // The keys of a mapping come in any order: a heading given before its drive is accepted.
  EXPECT_EQ(parse_scene(paper_with("robot:\n", "robot:\n  heading: 1.0\n  drive: differential\n"),
                        "t")
                .robot.heading,
            1.0);
  // holonomic spelt out is the default.
  EXPECT_EQ(parse_scene(paper_with("robot:\n", "robot:\n  drive: holonomic\n"), "t").robot.drive,
            Drive::kHolonomic);
  // One turn either way is the heading's range, its ends included: 2 pi is 6.283185307179586 as a
  // double.
  EXPECT_EQ(parse_scene(differential_with("heading: 0.0", "heading: 6.283185307179586"), "t")
                .robot.heading,
            2.0 * M_PI);
  EXPECT_EQ(parse_scene(differential_with("heading: 0.0", "heading: -6.283185307179586"), "t")
                .robot.heading,
            -2.0 * M_PI);

  EXPECT_EQ(parse_scene(paper_with("{noise: 0.2}", "{noise: 0.2, measures: position}"), "t")
                .measures,
            Measurement::kPosition);
  EXPECT_EQ(
      parse_scene(paper_with("{noise: 0.2}", "{noise: 0.2, measures: state}"), "t").measures,
      Measurement::kState);
}

TEST(SceneLoader, DropoutAndOcclusionAreRead) {
  const Scene s =
      parse_scene(paper_with("{noise: 0.2}", "{noise: 0.2, dropout: 0.3, occlusion: true}"), "t");
  EXPECT_EQ(s.observation_dropout, 0.3);
  EXPECT_TRUE(s.observation_occlusion);
  EXPECT_EQ(s.observation_noise, 0.2);
  // The ends of the range; occlusion spelt out as off.
  EXPECT_EQ(parse_scene(paper_with("{noise: 0.2}", "{noise: 0.2, dropout: 1}"), "t").observation_dropout, 1.0);
  EXPECT_EQ(parse_scene(paper_with("{noise: 0.2}", "{noise: 0.2, dropout: 0}"), "t").observation_dropout, 0.0);
  EXPECT_FALSE(parse_scene(paper_with("{noise: 0.2}", "{noise: 0.2, occlusion: false}"), "t")
                   .observation_occlusion);
  // The shipped scene of the sensor that loses the balloon: the paper's with 0.8 m obstacles.
  const Scene o = load_scene(kScenes + "occluded.yaml");
  EXPECT_EQ(o.observation_dropout, 0.3);
  EXPECT_TRUE(o.observation_occlusion);
  ASSERT_EQ(o.obstacles.size(), 4u);
  for (const Rect& r : o.obstacles) EXPECT_EQ(r.size, Vec2(0.8, 0.8));
}

// ---------------------------------------------------------------------------------------------
// The writer

TEST(SceneLoader, WrittenSceneReadsBackEqual) {
  Scene odd = paper_scene();
  odd.name = "odd \"quoted\" \\ name: with # and \xc3\xa9";
  odd.dt = 1.0 / 30.0;
  odd.duration = 240.0 / 30.0;
  odd.world_size = Vec2(7.25, 5.0 + 1e-13);
  odd.wind.center = Vec2(0.1 + 0.2, 2.0 / 3.0);  // 0.30000000000000004: needs all 17 digits
  odd.wind.phi = 1.0 / 7.0;
  odd.wind.phi_noise = 0.0;
  odd.wind.w_circular = 1e-300;
  odd.wind.friction_law = FrictionLaw::kQuadratic;
  odd.wind.turbulence = 0.123456789012345678;
  odd.wind.softening = 3e-7;
  odd.obstacles.push_back(Rect{Vec2(6.0, 3.0), Vec2(0.5, 1.0 / 3.0)});
  odd.robot.joints = Vec2(-M_PI, 2.0 * M_PI);  // the ends of one turn
  odd.balloon.start = Vec4(5.5, 1.0, -0.0, 2.5e-5);
  odd.balloon.restitution = 1.0;
  odd.observation_noise = 0.0;
  odd.contacts.base_balloon = false;
  odd.contacts.balloon_wall = false;
  Scene empty = paper_scene();
  empty.obstacles.clear();
  Scene turning = paper_scene();
  turning.robot.drive = Drive::kDifferential;
  turning.robot.heading = 1.0 / 3.0;
  turning.robot.max_turn_accel = 2.5;
  turning.measures = Measurement::kPosition;
  Scene losing = paper_scene();
  losing.observation_dropout = 0.1 + 0.2;  // 0.30000000000000004
  losing.observation_occlusion = true;

  for (const Scene& s : {paper_scene(), load_scene(kScenes + "gusty.yaml"), odd, empty, turning,
                         load_scene(kScenes + "gusty-differential.yaml"), losing,
                         load_scene(kScenes + "occluded.yaml")}) {
    const std::string yaml = scene_to_yaml(s);
    const Scene back = parse_scene(yaml, "written.yaml");
    expect_same_scene(back, s);
    EXPECT_EQ(scene_to_yaml(back), yaml);
  }
}

// A scene written before the drive and the measurement existed is written as it was: their keys
// appear only when not the default, and a holonomic base has no heading or turning limit to write.
TEST(SceneLoader, DefaultDriveAndMeasurementAreNotWritten) {
  const std::string paper = scene_to_yaml(paper_scene());
  const std::size_t robot = paper.find("robot:\n");
  ASSERT_NE(robot, std::string::npos) << paper;
  EXPECT_EQ(paper.substr(robot, paper.find("balloon:\n") - robot),
            "robot:\n"
            "  base: [0.5, 0.5]\n"
            "  joints: [0.785398, 2.8]\n"
            "  base_radius: 0.25\n"
            "  links: [0.5, 0.5]\n"
            "  max_base_accel: 2\n"
            "  max_joint_accel: 6\n"
            "  gripper: 0.2\n");
  EXPECT_NE(paper.find("\nobservation: {noise: 0.2}\n"), std::string::npos) << paper;
  for (const char* key : {"drive", "heading", "max_turn_accel", "measures"})
    EXPECT_EQ(paper.find(key), std::string::npos) << key;
  // Even a heading set in code: it does not apply to a holonomic base.
  Scene holonomic = paper_scene();
  holonomic.robot.heading = 1.0;
  EXPECT_EQ(scene_to_yaml(holonomic), paper);

  Scene turning = paper_scene();
  turning.robot.drive = Drive::kDifferential;
  turning.robot.heading = -0.5;
  turning.measures = Measurement::kPosition;
  const std::string t = scene_to_yaml(turning);
  EXPECT_NE(t.find("robot:\n  drive: differential\n  base: [0.5, 0.5]\n  heading: -0.5\n"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("  max_base_accel: 2\n  max_turn_accel: 6\n"), std::string::npos) << t;
  EXPECT_NE(t.find("\nobservation: {noise: 0.2, measures: position}\n"), std::string::npos) << t;
}

// The sensor's losses are written only when set: every scene without them is written as before.
TEST(SceneLoader, DropoutAndOcclusionAreWrittenOnlyWhenSet) {
  const std::string paper = scene_to_yaml(paper_scene());
  for (const char* key : {"dropout", "occlusion"}) EXPECT_EQ(paper.find(key), std::string::npos) << key;
  // Given as off in the file: still not written.
  const Scene off =
      parse_scene(paper_with("{noise: 0.2}", "{noise: 0.2, dropout: 0.0, occlusion: false}"), "t");
  EXPECT_EQ(scene_to_yaml(off), scene_to_yaml(parse_scene(paper_text(), "t")));
  Scene both = paper_scene();
  both.observation_dropout = 0.25;
  both.observation_occlusion = true;
  EXPECT_NE(scene_to_yaml(both).find("\nobservation: {noise: 0.2, dropout: 0.25, occlusion: true}\n"),
            std::string::npos)
      << scene_to_yaml(both);
  Scene occluded = paper_scene();
  occluded.observation_occlusion = true;
  EXPECT_NE(scene_to_yaml(occluded).find("\nobservation: {noise: 0.2, occlusion: true}\n"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Bad input: one test per class

TEST(SceneLoaderBadInput, SyntaxErrorKeepsYamlCppPosition) {
  // Line 4 is `world: {size: [6.0, 6.0]}`; the stray `]` is its 25th byte.
  expect_error(paper_with("[6.0, 6.0]}", "[6.0, 6.0]]}"), 4, 25, "(yaml)", "syntax error");
  // A second `:` on line 2 (`dt: 0.1: 2`): yaml-cpp points at it, the 8th byte.
  expect_error(paper_with("dt: 0.1 ", "dt: 0.1: 2"), 2, 8, "(yaml)", "illegal map value");
}

TEST(SceneLoaderBadInput, WrongTypeNamesTheFieldAndWhatWasFound) {
  expect_error(paper_with("dt: 0.1 ", "dt: fast"), 2, 5, "dt", "wrong type: got 'fast'");
  // A quoted number is a string (line 31 `catch_radius: 0.3`, value at byte 15).
  expect_error(paper_with("catch_radius: 0.3", "catch_radius: \"0.3\""), 31, 15, "catch_radius",
               "quoted string");
  // A mapping where a list is expected: line 20 `  base: [0.5, 0.5]`, value at byte 9.
  expect_error(paper_with("base: [0.5, 0.5]", "base: {x: 0.5}"), 20, 9, "robot.base",
               "got a mapping");
  // A word inside a list: the item's own position (line 23, `  links: [0.5, long]`, byte 16).
  expect_error(paper_with("links: [0.5, 0.5]", "links: [0.5, long]"), 23, 16, "robot.links[1]",
               "got 'long'");
  // An empty value is reported at its key (line 27 `  radius:`).
  expect_error(paper_with("radius: 0.125", "radius:"), 27, 3, "balloon.radius", "got nothing");
  expect_error(paper_text() + "contacts: {base_wall: yes}\n", 32, 23, "contacts.base_wall",
               "expected true or false");
  expect_error(paper_with("start: random", "start: randon"), 28, 10, "balloon.start",
               "did you mean 'random'?");
}

TEST(SceneLoaderBadInput, MissingRequiredKeyHasNoPositionAndNamesItsParent) {
  expect_error(paper_with("duration: 8.0", "#"), 0, 0, "duration",
               "missing required key at the top level");
  expect_error(paper_with("{size: [6.0, 6.0]}", "{}"), 0, 0, "world.size",
               "missing required key in 'world'");
  expect_error(paper_with("{center: [4.0, 2.0], size: [0.4, 0.4]}", "{center: [4.0, 2.0]}"), 0, 0,
               "obstacles[1].size", "missing required key in 'obstacles[1]'");
  const SceneError e = error_of(paper_with("name: paper", ""));
  EXPECT_EQ(std::string(e.what()),
            "t.yaml: name: missing required key at the top level "
            "(expected a non-empty name)");
}

TEST(SceneLoaderBadInput, UnknownKeySuggestsTheNearestName) {
  // Line 10 `  friction: 0.3`.
  expect_error(paper_with("friction: 0.3", "frction: 0.3"), 10, 3, "wind.frction",
               "unknown key (did you mean 'friction'?)");
  expect_error(paper_with("catch_radius:", "catch_raduis:"), 31, 1, "catch_raduis",
               "did you mean 'catch_radius'?");
  // Nothing near: the known names are listed.
  expect_error(paper_text() + "zzzzzz: 1\n", 32, 1, "zzzzzz", "expected one of: name, dt,");
}

TEST(SceneLoaderBadInput, DuplicateKeyIsReportedAtItsSecondOccurrence) {
  // A second `phi` after line 7: the new line 8.
  expect_error(paper_with("  phi_noise:", "  phi: 1.0\n  phi_noise:"), 8, 3, "wind.phi",
               "duplicate key, first given at 7:3");
  // In a flow mapping on line 9: `  weights: {circular: 1.0, circular: 2.0, ...`, second at
  // byte 28.
  expect_error(paper_with("central: 1.2", "circular: 2.0"), 9, 28, "wind.weights.circular",
               "duplicate key");
  expect_error(paper_text() + "name: again\n", 32, 1, "name", "first given at 1:1");
}

TEST(SceneLoaderBadInput, NonFiniteValuesAreRejected) {
  expect_error(paper_with("phi: -1.0", "phi: .nan"), 7, 8, "wind.phi", "non-finite value .nan");
  expect_error(paper_with("friction: 0.3", "friction: .inf"), 10, 13, "wind.friction", ".inf");
  expect_error(paper_with("[0.5, 0.5]", "[-.Inf, 0.5]"), 20, 10, "robot.base[0]", "-.Inf");
  // Overflows a double.
  expect_error(paper_with("dt: 0.1 ", "dt: 1e999"), 2, 5, "dt", "not representable");
}

TEST(SceneLoaderBadInput, OutOfRangeScalars) {
  struct Case {
    const char* from;
    const char* to;
    int line, column;
    const char* field;
  };
  const Case cases[] = {
      {"dt: 0.1 ", "dt: 0.0 ", 2, 5, "dt"},
      {"dt: 0.1 ", "dt: -0.1", 2, 5, "dt"},
      {"duration: 8.0", "duration: -8.0", 3, 11, "duration"},
      {"radius: 0.125", "radius: -0.125", 27, 11, "balloon.radius"},
      {"base_radius: 0.25", "base_radius: 0", 22, 16, "robot.base_radius"},
      {"{size: [6.0, 6.0]}", "{size: [6.0, 0]}", 4, 21, "world.size[1]"},
      {"size: [0.4, 0.4]}", "size: [-0.4, 0.4]}", 15, 33, "obstacles[0].size[0]"},
      {"links: [0.5, 0.5]", "links: [0.0, 0.5]", 23, 11, "robot.links[0]"},
      {"catch_radius: 0.3", "catch_radius: 0", 31, 15, "catch_radius"},
      {"catch_radius: 0.3", "catch_radius: -0.3", 31, 15, "catch_radius"},
      {"{noise: 0.2}", "{noise: -0.01}", 30, 22, "observation.noise"},
      {"friction: 0.3", "friction: -0.3", 10, 13, "wind.friction"},
      {"restitution: 0.5", "restitution: 1.01", 29, 16, "balloon.restitution"},
      {"restitution: 0.5", "restitution: -0.5", 29, 16, "balloon.restitution"},
      {"softening: 1.0e-4", "softening: 0.0", 13, 14, "wind.softening"},
      {"turbulence: 0.0", "turbulence: -0.8", 12, 15, "wind.turbulence"},
      {"phi_noise: 0.2", "phi_noise: -0.2", 8, 14, "wind.phi_noise"},
      {"max_base_accel: 2.0", "max_base_accel: 0", 24, 19, "robot.max_base_accel"},
      // A joint angle, like the heading, within one turn either way: 45 is degrees.
      {"joints: [0.785398, 2.8]", "joints: [45, 2.8]", 21, 12, "robot.joints[0]"},
      {"joints: [0.785398, 2.8]", "joints: [0.785398, -6.2831854]", 21, 22, "robot.joints[1]"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    expect_error(paper_with(c.from, c.to), c.line, c.column, c.field, "out of range");
  }
}

TEST(SceneLoaderBadInput, DurationMustBeAWholeNumberOfTicks) {
  // 8.05 s at 0.1 s is 80.5 ticks.
  expect_error(paper_with("duration: 8.0", "duration: 8.05"), 3, 11, "duration",
               "80.5 ticks (expected a whole number of ticks");
  // Shorter than one tick.
  expect_error(paper_with("duration: 8.0", "duration: 0.04"), 3, 11, "duration", "one tick");
  // 8 + 1e-8 is 1.25e-9 relative off a whole number: too far; 8 + 1e-12 is close enough.
  expect_error(paper_with("duration: 8.0", "duration: 8.00000001"), 3, 11, "duration", "ticks");
  EXPECT_EQ(parse_scene(paper_with("duration: 8.0", "duration: 8.000000000001"), "t").ticks(), 80);
  // 0.3 / 0.1 is 2.9999999999999996 in binary: still 3 ticks.
  EXPECT_EQ(parse_scene(paper_with("duration: 8.0", "duration: 0.3"), "t").ticks(), 3);
}

TEST(SceneLoaderBadInput, ObstacleMustLieInsideTheWorld) {
  // Obstacle 3 (line 18) moved to x = 5.9: it spans [5.7, 6.1].
  expect_error(paper_with("center: [4.0, 4.0]", "center: [5.9, 4.0]"), 18, 5, "obstacles[3]",
               "reaches outside the world: spans [5.7, 6.1]");
  // Touching the wall is allowed: 5.8 + 0.2 = 6 (up to rounding).
  EXPECT_NO_THROW(parse_scene(paper_with("center: [4.0, 4.0]", "center: [5.8, 4.0]"), "t"));
  expect_error(paper_with("center: [2.0, 2.0]", "center: [2.0, -3.0]"), 15, 5, "obstacles[0]",
               "outside");
}

TEST(SceneLoaderBadInput, RobotBaseMustBeClearOfObstacles) {
  // Inside obstacle 0 (the square [1.8, 2.2]^2).
  expect_error(paper_with("base: [0.5, 0.5]", "base: [2.0, 2.0]"), 20, 9, "robot.base",
               "overlaps obstacles[0]");
  // Centre outside the square but 0.2 m from its edge, within the 0.25 m radius.
  expect_error(paper_with("base: [0.5, 0.5]", "base: [1.6, 2.0]"), 20, 9, "robot.base",
               "overlaps obstacles[0]");
  // Diagonal: the corner (1.8, 1.8) is sqrt(0.02) = 0.141 m from (1.7, 1.7): overlap; from
  // (1.6, 1.6) it is 0.283 m: clear, though the bounding boxes overlap.
  expect_error(paper_with("base: [0.5, 0.5]", "base: [1.7, 1.7]"), 20, 9, "robot.base", "overlaps");
  EXPECT_NO_THROW(parse_scene(paper_with("base: [0.5, 0.5]", "base: [1.6, 1.6]"), "t"));
  // Through a wall.
  expect_error(paper_with("base: [0.5, 0.5]", "base: [0.2, 0.5]"), 20, 9, "robot.base",
               "outside the world");
}

TEST(SceneLoaderBadInput, GripperMustFitOnLinkTwoGivenOrByDefault) {
  // Given: at the gripper's value.
  const std::string with_gripper = paper_with("links: [0.5, 0.5]", "links: [0.5, 0.5]\n  gripper: 0.6");
  expect_error(with_gripper, 24, 12, "robot.gripper", "longer than link 2 (expected at most 0.5 m)");
  // By default (0.2 m) on a link 2 of 0.05 m (found by fuzz_scene: such a scene loaded, and its
  // written form, which spells the gripper out, did not): at link 2's value.
  expect_error(paper_with("links: [0.5, 0.5]", "links: [0.5, 0.05]"), 23, 10, "robot.links",
               "shorter than the default gripper (expected at least 0.2 m");
  // Equal lengths are allowed.
  EXPECT_NO_THROW(parse_scene(paper_with("links: [0.5, 0.5]", "links: [0.5, 0.2]"), "t"));
}

TEST(SceneLoaderBadInput, FixedBalloonStartMustBeInsideTheWorldAndClearOfObstacles) {
  // Line 28 `  start: random`: the value at byte 10.
  expect_error(paper_with("start: random", "start: [4.0, 2.0, 0, 0]"), 28, 10, "balloon.start",
               "overlaps obstacles[1]");
  expect_error(paper_with("start: random", "start: [3.0, 6.5, 0, 0]"), 28, 10, "balloon.start",
               "outside the world");
  // 0.1 m from the wall with a 0.125 m radius.
  expect_error(paper_with("start: random", "start: [5.9, 3.0, 0, 0]"), 28, 10, "balloon.start",
               "outside the world");
  EXPECT_NO_THROW(parse_scene(paper_with("start: random", "start: [5.875, 3.0, 0, 0]"), "t"));
}

// Box2D moves a body at most 2 m a step (b2_maxTranslation) and clamps a faster one; paper.yaml's
// dt = 0.1 s allows 20 m/s. A start velocity beyond a float's range (found by fuzz_scene) failed
// Box2D's assertion on the body's velocity.
TEST(SceneLoaderBadInput, FixedBalloonStartSpeedMustBeOneBox2DStepsInATick) {
  EXPECT_NO_THROW(parse_scene(paper_with("start: random", "start: [3.0, 3.0, 20.0, 0]"), "t"));
  EXPECT_NO_THROW(parse_scene(paper_with("start: random", "start: [3.0, 3.0, -12.0, 16.0]"), "t"));
  // |(12, 16.1)| = 20.08 m/s.
  expect_error(paper_with("start: random", "start: [3.0, 3.0, 12.0, 16.1]"), 28, 10,
               "balloon.start", "expected a speed at most 20 m/s");
  expect_error(paper_with("start: random", "start: [3.0, 3.0, 1e300, 0]"), 28, 10, "balloon.start",
               "moves the balloon more than 2 m in a tick");
  expect_error(paper_with("start: random", "start: [3.0, 3.0, 1e308, -1e308]"), 28, 10,
               "balloon.start", "expected a speed at most 20 m/s");
}

// paper.yaml's world is 6 m square, its diagonal 6 sqrt(2) = 8.48528137 m. An arm of 1e30 m failed an assertion of
// Box2D's time-of-impact solver.
TEST(SceneLoaderBadInput, TheArmMustBeNoLongerThanTheWorldsDiagonal) {
  EXPECT_NO_THROW(parse_scene(paper_with("links: [0.5, 0.5]", "links: [4.2, 4.2]"), "t"));
  // Line 23 `  links: [0.5, 0.5]`: the value at byte 10.
  expect_error(paper_with("links: [0.5, 0.5]", "links: [5.0, 3.6]"), 23, 10, "robot.links",
               "l1 + l2 = 8.6 m is longer than the world's diagonal (expected at most 8.48528137 m)");
  expect_error(paper_with("links: [0.5, 0.5]", "links: [1e30, 0.5]"), 23, 10, "robot.links",
               "longer than the world's diagonal");
}

TEST(SceneLoaderBadInput, WrongListLengths) {
  expect_error(paper_with("size: [6.0, 6.0]", "size: [6.0]"), 4, 15, "world.size",
               "wrong list length: got 1 item (expected [width, height], 2 numbers");
  expect_error(paper_with("start: random", "start: [1.0, 1.0, 0.0]"), 28, 10, "balloon.start",
               "got 3 items (expected [x, y, vx, vy], 4 numbers");
  expect_error(paper_with("joints: [0.785398, 2.8]", "joints: [0.785398, 2.8, 1]"), 21, 11,
               "robot.joints", "got 3 items");
}

TEST(SceneLoaderBadInput, UnknownFrictionLaw) {
  // Line 11 `  friction_law: paper`: the value at byte 17.
  expect_error(paper_with("friction_law: paper", "friction_law: quadratc"), 11, 17,
               "wind.friction_law", "unknown friction law 'quadratc' (did you mean 'quadratic'?");
  expect_error(paper_with("friction_law: paper", "friction_law: linear"), 11, 17,
               "wind.friction_law", "(expected paper or quadratic)");
}

TEST(SceneLoaderBadInput, UnknownDriveOrMeasurementListsTheAcceptedValues) {
  // The drive on the new line 20 after `robot:`; `  drive: ` is 9 bytes, so its value at byte 10.
  EXPECT_EQ(std::string(error_of(paper_with("robot:\n", "robot:\n  drive: tank\n")).what()),
            "t.yaml:20:10: robot.drive: unknown drive 'tank' (expected holonomic or differential)");
  expect_error(paper_with("robot:\n", "robot:\n  drive: diferential\n"), 20, 10, "robot.drive",
               "unknown drive 'diferential' (did you mean 'differential'? expected holonomic or "
               "differential)");
  expect_error(paper_with("robot:\n", "robot:\n  drive: [holonomic]\n"), 20, 10, "robot.drive",
               "wrong type: got a list of 1 item (expected holonomic or differential)");
  // Line 30 `observation: {noise: 0.2, measures: velocity}`: the value at byte 37.
  EXPECT_EQ(
      std::string(error_of(paper_with("{noise: 0.2}", "{noise: 0.2, measures: velocity}")).what()),
      "t.yaml:30:37: observation.measures: unknown measurement 'velocity' (expected state or "
      "position)");
  expect_error(paper_with("{noise: 0.2}", "{noise: 0.2, measures: postion}"), 30, 37,
               "observation.measures", "(did you mean 'position'?");
  // Misspelt keys.
  expect_error(paper_with("robot:\n", "robot:\n  drvie: differential\n"), 20, 3, "robot.drvie",
               "unknown key (did you mean 'drive'?)");
  expect_error(differential_with("max_turn_accel:", "max_turn_acel:"), 29, 3,
               "robot.max_turn_acel", "(did you mean 'max_turn_accel'?)");
  expect_error(paper_with("{noise: 0.2}", "{noise: 0.2, measure: state}"), 30, 27,
               "observation.measure", "(did you mean 'measures'?)");
}

TEST(SceneLoaderBadInput, DropoutAndOcclusionOutOfRangeOrOfTheWrongType) {
  // Line 30 `observation: {noise: 0.2, dropout: ...}`: the value at byte 36; `occlusion: ` one
  // longer than `measures: `, its value at byte 38.
  const auto dropout = [](const std::string& v) {
    return paper_with("{noise: 0.2}", "{noise: 0.2, dropout: " + v + "}");
  };
  const auto occlusion = [](const std::string& v) {
    return paper_with("{noise: 0.2}", "{noise: 0.2, occlusion: " + v + "}");
  };
  EXPECT_EQ(std::string(error_of(dropout("1.5")).what()),
            "t.yaml:30:36: observation.dropout: out of range: 1.5 (expected a number in [0, 1], "
            "probability per tick)");
  expect_error(dropout("-0.1"), 30, 36, "observation.dropout", "out of range: -0.1");
  expect_error(dropout(".nan"), 30, 36, "observation.dropout", "non-finite value .nan");
  expect_error(dropout("\"0.3\""), 30, 36, "observation.dropout", "quoted string");
  expect_error(dropout("often"), 30, 36, "observation.dropout", "wrong type: got 'often'");
  expect_error(dropout("[0.3]"), 30, 36, "observation.dropout", "wrong type: got a list of 1 item");
  EXPECT_EQ(std::string(error_of(occlusion("1")).what()),
            "t.yaml:30:38: observation.occlusion: wrong type: got '1' (expected true or false)");
  expect_error(occlusion("yes"), 30, 38, "observation.occlusion", "(expected true or false)");
  expect_error(occlusion("[true]"), 30, 38, "observation.occlusion", "wrong type: got a list");
  // Misspelt, at the key (byte 27); and given twice.
  expect_error(paper_with("{noise: 0.2}", "{noise: 0.2, dropuot: 0.3}"), 30, 27,
               "observation.dropuot", "unknown key (did you mean 'dropout'?)");
  expect_error(paper_with("{noise: 0.2}", "{noise: 0.2, occlusoin: true}"), 30, 27,
               "observation.occlusoin", "(did you mean 'occlusion'?)");
  expect_error(paper_with("{noise: 0.2}", "{noise: 0.2, dropout: 0.1, dropout: 0.2}"), 30, 41,
               "observation.dropout", "duplicate key");
}

// A holonomic base has no heading and does not turn: its heading or turning limit would be
// ignored, so it is refused, at the key.
TEST(SceneLoaderBadInput, DifferentialKeysAreRefusedOnAHolonomicBase) {
  // The heading on the new line 21, after `  base:`, with no drive key.
  EXPECT_EQ(std::string(error_of(paper_with("  joints:", "  heading: 0.5\n  joints:")).what()),
            "t.yaml:21:3: robot.heading: only a differential base has a heading, and this robot's "
            "drive is holonomic by default (expected drive: differential, or no heading key)");
  // With `drive: holonomic` on line 20 the turning limit, after max_base_accel, is on line 26.
  const std::string holonomic = paper_with("robot:\n", "robot:\n  drive: holonomic\n");
  EXPECT_EQ(std::string(error_of(with(holonomic, "  max_joint_accel:",
                                      "  max_turn_accel: 6.0\n  max_joint_accel:"))
                            .what()),
            "t.yaml:26:3: robot.max_turn_accel: only a differential base has a turning limit, and "
            "this robot's drive is holonomic (expected drive: differential, or no max_turn_accel "
            "key)");
  // Refused whatever its value, even the default.
  expect_error(with(holonomic, "  joints:", "  heading: .nan\n  joints:"), 22, 3, "robot.heading",
               "only a differential base has a heading");
  expect_error(paper_with("  joints:", "  heading: 0.0\n  joints:"), 21, 3, "robot.heading",
               "holonomic by default");
}

TEST(SceneLoaderBadInput, DifferentialKeysOutOfRangeOrOfTheWrongType) {
  // paper-differential.yaml line 24 `  heading: 0.0`: the value at byte 12.
  EXPECT_EQ(std::string(error_of(differential_with("heading: 0.0", "heading: 7.0")).what()),
            "t.yaml:24:12: robot.heading: out of range: 7 (expected a number in [-2 pi, 2 pi], rad)");
  // Just past one turn (2 pi is 6.28318530717958647...).
  expect_error(differential_with("heading: 0.0", "heading: -6.2831854"), 24, 12, "robot.heading",
               "out of range");
  expect_error(differential_with("heading: 0.0", "heading: .nan"), 24, 12, "robot.heading",
               "non-finite value .nan (expected a finite number in [-2 pi, 2 pi], rad)");
  expect_error(differential_with("heading: 0.0", "heading: north"), 24, 12, "robot.heading",
               "wrong type: got 'north'");
  // Line 29 `  max_turn_accel: 6.0`: the value at byte 19.
  EXPECT_EQ(
      std::string(error_of(differential_with("max_turn_accel: 6.0", "max_turn_accel: 0")).what()),
      "t.yaml:29:19: robot.max_turn_accel: out of range: 0 (expected a number > 0, rad/s^2)");
  expect_error(differential_with("max_turn_accel: 6.0", "max_turn_accel: -6.0"), 29, 19,
               "robot.max_turn_accel", "out of range");
  // A differential base's max_base_accel limits its forward acceleration (line 28, byte 19).
  expect_error(differential_with("max_base_accel: 2.0", "max_base_accel: 0"), 28, 19,
               "robot.max_base_accel", "(expected a number > 0, m/s^2 forward)");
}

TEST(SceneLoaderBadInput, EmptyFile) {
  for (const char* text : {"", "\n\n", "# only a comment\n", "---\n", "~\n"}) {
    SCOPED_TRACE(text);
    expect_error(text, 1, 1, "(file)", "empty file");
  }
}

TEST(SceneLoaderBadInput, BinaryFileIsReportedWhereFound) {
  // A NUL byte after `name: pa` on line 1.
  expect_error(paper_with("name: paper", std::string("name: pa\0er", 11)), 1, 9, "(file)",
               "NUL byte");
  // An invalid UTF-8 byte (a lone continuation byte) in the comment of line 7, after `  phi: -1.0
  // `.
  expect_error(paper_with("phi: -1.0 ", "phi: -1.0 \x80"), 7, 13, "(file)", "invalid UTF-8");
  // An overlong encoding of '/' and a UTF-8-encoded surrogate on line 2.
  expect_error(paper_with("dt: 0.1 ", "dt: 0.1 #\xc0\xaf"), 2, 10, "(file)", "invalid UTF-8");
  expect_error(paper_with("dt: 0.1 ", "dt: 0.1 #\xed\xa0\x80"), 2, 10, "(file)", "invalid UTF-8");
  // The start of a PNG file.
  expect_error(std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16), 1, 1, "(file)", "binary file");
  // Non-ASCII text is fine (the shipped comments hold φ and √).
  EXPECT_NO_THROW(parse_scene(paper_text(), "t"));
}

TEST(SceneLoaderBadInput, TopLevelThatIsNotAMapping) {
  expect_error("- name: paper\n- dt: 0.1\n", 1, 1, "(top level)", "got a list of 2 items");
  expect_error("just words\n", 1, 1, "(top level)", "not a mapping");
  expect_error("\n\n  42\n", 3, 3, "(top level)", "not a mapping");
  // A second document after the scene: its `---` is line 32.
  expect_error(paper_text() + "---\nname: other\n", 32, 1, "(file)", "more than one YAML document");
}

TEST(SceneLoaderBadInput, UnreadableFile) {
  const std::string path = kScenes + "no-such-scene.yaml";
  try {
    load_scene(path);
    FAIL() << "loaded a missing file";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.line, 0);
    EXPECT_EQ(e.field, "(file)");
    EXPECT_EQ(std::string(e.what()),
              path + ": (file): no such file (expected a readable scene file)");
  }
  EXPECT_THROW(load_scene(kScenes), SceneError);  // a directory
}

TEST(SceneLoaderBadInput, MessageIsExactlyOneLineInTheDocumentedFormat) {
  EXPECT_EQ(std::string(error_of(paper_with("dt: 0.1 ", "dt: -0.1")).what()),
            "t.yaml:2:5: dt: out of range: -0.1 (expected a number > 0, s per tick)");
  EXPECT_EQ(std::string(error_of(paper_with("friction: 0.3", "frction: 0.3")).what()),
            "t.yaml:10:3: wind.frction: unknown key (did you mean 'friction'?)");
  // A key holding a line break is escaped, so the message stays one line.
  const SceneError e = error_of(paper_text() + "\"a\\nb\": 1\n");
  EXPECT_EQ(e.field, "a\\nb");
  EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Whatever the bytes: SceneError or a scene, never another exception or a crash.

TEST(SceneLoaderFuzz, MutatedAndRandomBytesGiveOnlySceneErrors) {
  Rng rng(20240601);
  const std::string base = paper_text();
  const std::string specials = "[]{}:,-?&*!|>'\"%@`#~\t\n\r\\ .0123456789e+";
  auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng.uniform() * n); };
  int accepted = 0;
  int rejected = 0;
  for (int trial = 0; trial < 600; ++trial) {
    std::string t;
    const int kind = trial % 6;
    if (kind == 5) {  // pure random bytes, short and long
      const std::size_t n = pick(trial % 2 ? 64 : 2048);
      for (std::size_t i = 0; i < n; ++i) t += static_cast<char>(pick(256));
    } else {
      t = base;
      const int edits = 1 + static_cast<int>(pick(8));
      for (int k = 0; k < edits && !t.empty(); ++k) {
        const std::size_t at = pick(t.size());
        switch (kind) {
          case 0:  // overwrite with a YAML special character
            t[at] = specials[pick(specials.size())];
            break;
          case 1:  // overwrite with any byte
            t[at] = static_cast<char>(pick(256));
            break;
          case 2:  // delete a run
            t.erase(at, 1 + pick(20));
            break;
          case 3: {  // copy a run elsewhere (duplicate keys, nesting)
            const std::string run = t.substr(pick(t.size()), 1 + pick(40));
            t.insert(at, run);
            break;
          }
          case 4:  // truncate, or open deep nesting
            if (k == 0)
              t.resize(at);
            else
              t.insert(at, std::string(1 + pick(3000), "[{"[pick(2)]));
            break;
        }
      }
    }
    try {
      parse_scene(t, "fuzz.yaml");
      ++accepted;
    } catch (const SceneError& e) {
      ++rejected;
      const std::string w = e.what();
      ASSERT_EQ(w.find('\n'), std::string::npos) << w;
      ASSERT_EQ(w.rfind("fuzz.yaml", 0), 0u) << w;
      ASSERT_FALSE(e.field.empty()) << w;
    } catch (const std::exception& e) {
      FAIL() << "trial " << trial << ": not a SceneError: " << e.what();
    } catch (...) {
      FAIL() << "trial " << trial << ": unknown exception";
    }
  }
  EXPECT_EQ(accepted + rejected, 600);
  EXPECT_GT(rejected, 300);  // the mutations do break most files
}

// Inputs known to hang, exhaust memory or recurse deeply in some yaml-cpp versions.
TEST(SceneLoaderFuzz, KnownYamlCppTrapsGiveSceneErrors) {
  const std::string traps[] = {
      // YAML::LoadAll in 0.7 loops forever, allocating, on this (falcosecurity/falco#3281).
      "\n- macro: exclude_commands\n  condition:\n    (user.uid = 1001 and proc.args in (\n"
      "\"/usr/local/bin/script_metrics.sh\",\n    \"-c rsync\"\n    )  )  \n",
      "[[:",                          // out of memory in 0.6 (jbeder/yaml-cpp#793)
      "{!\xdb:",                      // the same
      std::string(100000, '['),       // deep recursion in the parser
      std::string(50000, '{') + "a",  //
      "a: &x [*x, *x]\nb: *x\n",      // a self-referencing alias
      "- &a [a, a, a]\n- &b [*a, *a, *a]\n- &c [*b, *b, *b]\n- [*c, *c, *c]\n",
  };
  for (const std::string& t : traps) {
    SCOPED_TRACE(t.substr(0, 40));
    EXPECT_THROW(parse_scene(t, "trap.yaml"), SceneError);
  }
}

}  // namespace
}  // namespace bc
