#include "engine/scene_schema.hpp"

#include <cmath>
#include <vector>

#include "engine/scene_yaml.hpp"

namespace bc {
namespace {

using scene_yaml::describe;
using scene_yaml::Entries;
using scene_yaml::Entry;
using scene_yaml::num;
using scene_yaml::Pos;
using scene_yaml::printable;
using scene_yaml::Range;
using scene_yaml::Reader;

// Scene::ticks() returns an int, and an episode of 10^7 ticks is already hours of simulation.
constexpr double kMaxTicks = 1e7;
// Box2D is tuned for bodies of 0.1 to 10 m; a world beyond a kilometre is a units mistake.
constexpr double kMaxWorldSize = 1000.0;
// `duration` must be a whole number of ticks to this relative precision (0.1 is not exact in
// binary).
constexpr double kTickTolerance = 1e-9;
// Geometry checks allow touching: values like 5.8 + 0.2 land a rounding error past 6.
constexpr double kGeometryTolerance = 1e-9;  // m

// Distance from p to the closest point of the rectangle (0 inside it).
double distance_to_rect(const Vec2& p, const Rect& r) {
  const double dx = std::max(std::abs(p.x() - r.center.x()) - 0.5 * r.size.x(), 0.0);
  const double dy = std::max(std::abs(p.y() - r.center.y()) - 0.5 * r.size.y(), 0.0);
  return std::hypot(dx, dy);
}

bool circle_inside_world(const Vec2& p, double radius, const Vec2& world) {
  const double t = kGeometryTolerance;
  return p.x() - radius >= -t && p.y() - radius >= -t && p.x() + radius <= world.x() + t &&
         p.y() + radius <= world.y() + t;
}

// The enum value whose word e holds.
template <typename E, std::size_t N>
E enum_value(const Reader& r, const Entry& e, const char* what, const EnumName<E> (&table)[N]) {
  std::vector<std::string> words;
  for (const EnumName<E>& n : table) words.push_back(n.name);
  return table[r.word(e, what, words)].value;
}

// Reads one scene, section by section in the order of the file format, so that the first problem
// reported is the same whatever the order of the keys in the file.
class SceneReader {
 public:
  SceneReader(const Reader& reader, const YAML::Node& root)
      : r_(reader),
        top_(r_.entries(root, {1, 1}, "",
                        {"name", "dt", "duration", "world", "wind", "obstacles", "robot",
                         "balloon", "observation", "catch_radius", "contacts"},
                        "a mapping of scene keys")) {
    s_.source = r_.source();
  }

  Scene read() {
    read_name();
    read_timing();
    read_world();
    read_wind();
    read_obstacles();
    read_robot();
    read_balloon();
    read_observation();
    if (const Entry* e = top_.find("catch_radius"))
      s_.catch_radius = r_.number(*e, Range::kPositive, "m");
    read_contacts();
    return s_;
  }

 private:
  void read_name() {
    const char* expected = "a non-empty name";
    const Entry& e = r_.required(top_, "", "name", expected);
    s_.name = r_.string_value(e, expected);
    if (s_.name.empty())
      r_.fail(e.pos, e.field, std::string("empty name (expected ") + expected + ")");
    for (const char c : s_.name)
      if (static_cast<unsigned char>(c) < 0x20u || c == 0x7F)
        r_.fail(e.pos, e.field,
                "control character in name \"" + printable(s_.name) +
                    "\" (expected printable text)");
  }

  void read_timing() {
    const Entry& dt =
        r_.required(top_, "", "dt", Reader::number_text(Range::kPositive, "s per tick"));
    s_.dt = r_.number(dt, Range::kPositive, "s per tick");
    const Entry& duration =
        r_.required(top_, "", "duration", Reader::number_text(Range::kPositive, "s"));
    s_.duration = r_.number(duration, Range::kPositive, "s");
    const double ticks = s_.duration / s_.dt;
    const double whole = std::round(ticks);
    const std::string expected = "a whole number of ticks of dt = " + num(s_.dt) + " s";
    if (whole < 1.0)
      r_.fail(duration.pos, duration.field,
              "shorter than one tick: " + num(s_.duration) + " s (expected " + expected + ")");
    if (std::abs(s_.duration - whole * s_.dt) > kTickTolerance * s_.duration)
      r_.fail(duration.pos, duration.field,
              num(s_.duration) + " s is " + num(ticks) + " ticks (expected " + expected +
                  ", within 1e-9 relative)");
    if (whole > kMaxTicks)
      r_.fail(duration.pos, duration.field,
              "too long: " + num(whole) + " ticks (expected at most 1e7 ticks)");
  }

  void read_world() {
    const Entry& world = r_.required(top_, "", "world", "a mapping {size: [width, height]}");
    const Entries w =
        r_.entries(world.value, world.pos, "world", {"size"}, "a mapping {size: [width, height]}");
    const Entry& size = r_.required(w, "world", "size", "[width, height], 2 numbers > 0, m");
    s_.world_size = r_.vec<2>(size, "[width, height]", Range::kPositive, "m");
    for (int i = 0; i < 2; ++i)
      if (s_.world_size[i] > kMaxWorldSize)
        r_.fail(size.pos, size.field,
                "out of range: " + num(s_.world_size[i]) + " m (expected at most 1000 m per side)");
  }

  // The world's size read, so the centre's default (the world's centre) and its check can use it.
  void read_wind() {
    s_.wind.center = 0.5 * s_.world_size;
    Pos center_pos;
    if (const Entry* wind = top_.find("wind")) {
      const Entries w = r_.entries(wind->value, wind->pos, "wind",
                                   {"center", "phi", "phi_noise", "weights", "friction",
                                    "friction_law", "turbulence", "softening"},
                                   "a mapping of wind keys");
      if (const Entry* e = w.find("center")) {
        s_.wind.center = r_.vec<2>(*e, "[x, y]", Range::kAny, "m");
        center_pos = e->pos;
      }
      if (const Entry* e = w.find("phi")) s_.wind.phi = r_.number(*e, Range::kAny, "");
      if (const Entry* e = w.find("phi_noise"))
        s_.wind.phi_noise = r_.number(*e, Range::kNonNegative, "relative to |phi|");
      if (const Entry* weights = w.find("weights")) {
        const Entries k = r_.entries(weights->value, weights->pos, "wind.weights",
                                     {"circular", "central", "obstacles"},
                                     "a mapping {circular, central, obstacles}");
        if (const Entry* e = k.find("circular"))
          s_.wind.w_circular = r_.number(*e, Range::kNonNegative, "");
        if (const Entry* e = k.find("central"))
          s_.wind.w_central = r_.number(*e, Range::kNonNegative, "");
        if (const Entry* e = k.find("obstacles"))
          s_.wind.w_obstacles = r_.number(*e, Range::kNonNegative, "");
      }
      if (const Entry* e = w.find("friction"))
        s_.wind.friction = r_.number(*e, Range::kNonNegative, "1/m");
      if (const Entry* e = w.find("friction_law"))
        s_.wind.friction_law = enum_value(r_, *e, "friction law", kFrictionLawNames);
      if (const Entry* e = w.find("turbulence"))
        s_.wind.turbulence = r_.number(*e, Range::kNonNegative, "m/s per sqrt(s)");
      if (const Entry* e = w.find("softening"))
        s_.wind.softening = r_.number(*e, Range::kPositive, "m^2");
    }
    if (!circle_inside_world(s_.wind.center, 0.0, s_.world_size))
      r_.fail(center_pos, "wind.center",
              "outside the world: " + num(s_.wind.center) + " (expected a point in [0, " +
                  num(s_.world_size.x()) + "] x [0, " + num(s_.world_size.y()) + "])");
  }

  void read_obstacles() {
    const char* expected = "a list of {center: [x, y], size: [width, height]}, possibly []";
    const Entry& obstacles = r_.required(top_, "", "obstacles", expected);
    if (!obstacles.value.IsSequence())
      r_.fail(obstacles.pos, obstacles.field,
              "wrong type: got " + describe(obstacles.value) + " (expected " + expected + ")");
    const std::vector<YAML::Node> list = scene_yaml::items(obstacles.value);
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YAML::Node& item = list[i];
      const std::string path = "obstacles[" + std::to_string(i) + "]";
      const Pos p = item.IsNull() ? obstacles.pos : scene_yaml::pos_or(item, obstacles.pos);
      const Entries o = r_.entries(item, p, path, {"center", "size"},
                                   "a mapping {center: [x, y], size: [width, height]}");
      Rect rect;
      rect.center = r_.vec<2>(r_.required(o, path, "center", "[x, y], 2 numbers, m"), "[x, y]",
                              Range::kAny, "m");
      rect.size = r_.vec<2>(r_.required(o, path, "size", "[width, height], 2 numbers > 0, m"),
                            "[width, height]", Range::kPositive, "m");
      const double t = kGeometryTolerance;
      const Vec2 lo = rect.center - 0.5 * rect.size;
      const Vec2 hi = rect.center + 0.5 * rect.size;
      if (lo.x() < -t || lo.y() < -t || hi.x() > s_.world_size.x() + t ||
          hi.y() > s_.world_size.y() + t)
        r_.fail(p, path,
                "reaches outside the world: spans [" + num(lo.x()) + ", " + num(hi.x()) + "] x [" +
                    num(lo.y()) + ", " + num(hi.y()) + "] (expected inside [0, " +
                    num(s_.world_size.x()) + "] x [0, " + num(s_.world_size.y()) + "])");
      s_.obstacles.push_back(rect);
      obstacle_pos_.push_back(p);
    }
  }

  void read_robot() {
    RobotParams& robot = s_.robot;
    Pos base_pos;
    if (const Entry* section = top_.find("robot")) {
      const Entries r =
          r_.entries(section->value, section->pos, "robot",
                     {"drive", "base", "heading", "joints", "base_radius", "links",
                      "max_base_accel", "max_turn_accel", "max_joint_accel", "gripper"},
                     "a mapping of robot keys");
      const Entry* drive = r.find("drive");
      if (drive) robot.drive = enum_value(r_, *drive, "drive", kDriveNames);
      const bool differential = robot.drive == Drive::kDifferential;
      if (const Entry* e = r.find("base")) {
        robot.base = r_.vec<2>(*e, "[x, y]", Range::kAny, "m");
        base_pos = e->pos;
      }
      if (const Entry* e = differential_key(r, drive, "heading", "a heading"))
        robot.heading = r_.number(*e, Range::kOneTurn, "rad");
      if (const Entry* e = r.find("joints"))
        robot.joints = r_.vec<2>(*e, "[theta1, theta2]", Range::kOneTurn, "rad");
      if (const Entry* e = r.find("base_radius"))
        robot.base_radius = r_.number(*e, Range::kPositive, "m");
      Pos links_pos;
      if (const Entry* e = r.find("links")) {
        robot.links = r_.vec<2>(*e, "[l1, l2]", Range::kPositive, "m");
        links_pos = e->pos;
        // An arm longer than the world's diagonal cannot move in it, and one far longer breaks
        // Box2D's float geometry (an assertion of its time-of-impact solver).
        const double diagonal = s_.world_size.norm();
        if (!(robot.links.sum() <= diagonal + kGeometryTolerance))
          r_.fail(links_pos, "robot.links",
                  "the arm's reach l1 + l2 = " + num(robot.links.sum()) +
                      " m is longer than the world's diagonal (expected at most " + num(diagonal) + " m)");
      }
      if (const Entry* e = r.find("max_base_accel"))
        robot.max_base_accel = r_.number(*e, Range::kPositive,
                                         differential ? "m/s^2 forward" : "m/s^2 per axis");
      if (const Entry* e = differential_key(r, drive, "max_turn_accel", "a turning limit"))
        robot.max_turn_accel = r_.number(*e, Range::kPositive, "rad/s^2");
      if (const Entry* e = r.find("max_joint_accel"))
        robot.max_joint_accel = r_.number(*e, Range::kPositive, "rad/s^2 per joint");
      const Entry* gripper = r.find("gripper");
      if (gripper) robot.gripper = r_.number(*gripper, Range::kNonNegative, "m");
      // Checked with the default gripper too: a short link 2 alone makes it too long.
      if (robot.gripper > robot.links[1]) {
        if (gripper)
          r_.fail(gripper->pos, "robot.gripper",
                  "the gripper (" + num(robot.gripper) +
                      " m) is longer than link 2 (expected at most " + num(robot.links[1]) + " m)");
        r_.fail(links_pos, "robot.links",
                "link 2 (" + num(robot.links[1]) +
                    " m) is shorter than the default gripper (expected at least " +
                    num(robot.gripper) + " m, or a shorter robot.gripper)");
      }
    }
    if (!circle_inside_world(robot.base, robot.base_radius, s_.world_size))
      r_.fail(base_pos, "robot.base",
              "the base (radius " + num(robot.base_radius) + " m at " + num(robot.base) +
                  ") reaches outside the world (expected a base inside [0, " +
                  num(s_.world_size.x()) + "] x [0, " + num(s_.world_size.y()) + "])");
    for (std::size_t i = 0; i < s_.obstacles.size(); ++i) {
      if (distance_to_rect(robot.base, s_.obstacles[i]) < robot.base_radius - kGeometryTolerance)
        r_.fail(base_pos, "robot.base",
                "the base (radius " + num(robot.base_radius) + " m at " + num(robot.base) +
                    ") overlaps obstacles[" + std::to_string(i) + "] at line " +
                    std::to_string(obstacle_pos_[i].line) +
                    " (expected a base clear of every obstacle)");
    }
  }

  // The entry `key` of a robot whose drive must be differential for it (a holonomic base has no
  // heading and does not turn: a key that would be ignored is refused instead); null if absent.
  // drive is the robot's `drive` entry, null when the drive is the default.
  const Entry* differential_key(const Entries& robot, const Entry* drive, const char* key,
                                const char* what) const {
    const Entry* e = robot.find(key);
    if (e != nullptr && s_.robot.drive != Drive::kDifferential)
      r_.fail(e->key_pos, e->field,
              std::string("only a differential base has ") + what + ", and this robot's drive is " +
                  (drive ? "holonomic" : "holonomic by default") +
                  " (expected drive: differential, or no " + key + " key)");
    return e;
  }

  void read_balloon() {
    BalloonSpec& balloon = s_.balloon;
    Pos start_pos;
    if (const Entry* section = top_.find("balloon")) {
      const Entries b = r_.entries(section->value, section->pos, "balloon",
                                   {"radius", "start", "restitution"}, "a mapping of balloon keys");
      if (const Entry* e = b.find("radius")) balloon.radius = r_.number(*e, Range::kPositive, "m");
      if (const Entry* e = b.find("start")) {
        start_pos = e->pos;
        if (e->value.IsScalar() && e->value.Scalar() == "random") {
          balloon.start.reset();
        } else if (e->value.IsSequence()) {
          balloon.start = r_.vec<4>(*e, "[x, y, vx, vy]", Range::kAny, "m and m/s");
        } else {
          std::string hint = "(expected random or [x, y, vx, vy])";
          if (e->value.IsScalar() && scene_yaml::edit_distance(e->value.Scalar(), "random") <= 2)
            hint = "(did you mean 'random'? expected random or [x, y, vx, vy])";
          r_.fail(e->pos, e->field, "wrong type: got " + describe(e->value) + " " + hint);
        }
      }
      if (const Entry* e = b.find("restitution"))
        balloon.restitution = r_.number(*e, Range::kUnit, "");
    }
    if (balloon.start) {
      // A start beyond the step Box2D allows would not move as given; one beyond a float's range
      // fails Box2D's assertions.
      const double speed = balloon.start->tail<2>().norm();
      if (!(speed * s_.dt <= kMaxStepTravel))
        r_.fail(start_pos, "balloon.start",
                "a start speed of " + num(speed) + " m/s moves the balloon more than " +
                    num(kMaxStepTravel) + " m in a tick of dt = " + num(s_.dt) +
                    " s, the most Box2D steps a body (expected a speed at most " +
                    num(kMaxStepTravel / s_.dt) + " m/s)");
      const Vec2 p = balloon.start->head<2>();
      if (!circle_inside_world(p, balloon.radius, s_.world_size))
        r_.fail(start_pos, "balloon.start",
                "the balloon (radius " + num(balloon.radius) + " m at " + num(p) +
                    ") reaches outside the world (expected a start inside [0, " +
                    num(s_.world_size.x()) + "] x [0, " + num(s_.world_size.y()) + "])");
      for (std::size_t i = 0; i < s_.obstacles.size(); ++i) {
        if (distance_to_rect(p, s_.obstacles[i]) < balloon.radius - kGeometryTolerance)
          r_.fail(start_pos, "balloon.start",
                  "the balloon (radius " + num(balloon.radius) + " m at " + num(p) +
                      ") overlaps obstacles[" + std::to_string(i) + "] at line " +
                      std::to_string(obstacle_pos_[i].line) +
                      " (expected a start clear of every obstacle)");
      }
    } else {
      // `random` draws the position in [0.5, size - 0.5] per axis.
      if (s_.world_size.x() <= 1.0 || s_.world_size.y() <= 1.0)
        r_.fail(start_pos, "balloon.start",
                "random start in a world of size " + num(s_.world_size) +
                    " (expected a world larger than 1 m per side, or a fixed [x, y, vx, vy])");
      if (balloon.radius > 0.5)
        r_.fail(start_pos, "balloon.start",
                "random start with a balloon of radius " + num(balloon.radius) +
                    " m, which can touch a wall (expected radius <= 0.5 m, or a fixed [x, y, vx, "
                    "vy])");
    }
  }

  void read_observation() {
    if (const Entry* section = top_.find("observation")) {
      const Entries o = r_.entries(section->value, section->pos, "observation",
                                   {"noise", "measures", "dropout", "occlusion"},
                                   "a mapping {noise, measures, dropout, occlusion}");
      if (const Entry* e = o.find("noise"))
        s_.observation_noise = r_.number(*e, Range::kNonNegative, "std. dev. per m of distance");
      if (const Entry* e = o.find("measures"))
        s_.measures = enum_value(r_, *e, "measurement", kMeasurementNames);
      if (const Entry* e = o.find("dropout"))
        s_.observation_dropout = r_.number(*e, Range::kUnit, "probability per tick");
      if (const Entry* e = o.find("occlusion")) s_.observation_occlusion = r_.boolean(*e);
    }
  }

  void read_contacts() {
    const Entry* section = top_.find("contacts");
    if (section == nullptr) return;
    std::vector<const char*> names;
    for (const ContactPairName& p : kContactPairs) names.push_back(p.name);
    const Entries c =
        r_.entries(section->value, section->pos, "contacts", names, "a mapping of pair names to true or false");
    for (const ContactPairName& p : kContactPairs) {
      if (const Entry* e = c.find(p.name)) s_.contacts[p.pair] = r_.boolean(*e);
    }
  }

  const Reader& r_;
  Scene s_;  // Scene's defaults are the paper's values (docs/scene-format.md)
  const Entries top_;
  std::vector<Pos> obstacle_pos_;  // where each obstacle was given, for the overlap messages
};

}  // namespace

Scene scene_from_text(const std::string& text, const std::string& source) {
  const Reader reader(source);
  const YAML::Node root = reader.document(text);
  return SceneReader(reader, root).read();
}

}  // namespace bc
