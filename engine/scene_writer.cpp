// scene_to_yaml (engine/scene_loader.hpp): a Scene written back in the schema of
// docs/scene-format.md, every key that applies spelt out.
#include <cmath>
#include <charconv>
#include <cstdio>
#include <sstream>

#include "engine/scene_loader.hpp"
#include "engine/scene_schema.hpp"

namespace bc {
namespace {

// Shortest text that reads back to the same double.
std::string fmt(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string fmt(const Vec2& v) { return "[" + fmt(v.x()) + ", " + fmt(v.y()) + "]"; }

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20u || c == 0x7Fu) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string boolean_text(bool b) { return b ? "true" : "false"; }

}  // namespace

std::string scene_to_yaml(const Scene& s) {
  std::ostringstream o;
  o << "# The fully resolved scene, every key written (docs/scene-format.md).\n";
  o << "name: " << quoted(s.name) << "\n";
  o << "dt: " << fmt(s.dt) << "\n";
  o << "duration: " << fmt(s.duration) << "\n";
  o << "world: {size: " << fmt(s.world_size) << "}\n";
  o << "wind:\n";
  o << "  center: " << fmt(s.wind.center) << "\n";
  o << "  phi: " << fmt(s.wind.phi) << "\n";
  o << "  phi_noise: " << fmt(s.wind.phi_noise) << "\n";
  o << "  weights: {circular: " << fmt(s.wind.w_circular) << ", central: " << fmt(s.wind.w_central)
    << ", obstacles: " << fmt(s.wind.w_obstacles) << "}\n";
  o << "  friction: " << fmt(s.wind.friction) << "\n";
  o << "  friction_law: " << name_of(kFrictionLawNames, s.wind.friction_law) << "\n";
  o << "  turbulence: " << fmt(s.wind.turbulence) << "\n";
  o << "  softening: " << fmt(s.wind.softening) << "\n";
  if (s.obstacles.empty()) {
    o << "obstacles: []\n";
  } else {
    o << "obstacles:\n";
    for (const Rect& r : s.obstacles)
      o << "  - {center: " << fmt(r.center) << ", size: " << fmt(r.size) << "}\n";
  }
  // A differential base's keys only for a differential base (the loader refuses them otherwise),
  // so that a holonomic scene is written as before they existed.
  const bool differential = s.robot.drive == Drive::kDifferential;
  o << "robot:\n";
  if (differential) o << "  drive: " << name_of(kDriveNames, s.robot.drive) << "\n";
  o << "  base: " << fmt(s.robot.base) << "\n";
  if (differential) o << "  heading: " << fmt(s.robot.heading) << "\n";
  o << "  joints: " << fmt(s.robot.joints) << "\n";
  o << "  base_radius: " << fmt(s.robot.base_radius) << "\n";
  o << "  links: " << fmt(s.robot.links) << "\n";
  o << "  max_base_accel: " << fmt(s.robot.max_base_accel) << "\n";
  if (differential) o << "  max_turn_accel: " << fmt(s.robot.max_turn_accel) << "\n";
  o << "  max_joint_accel: " << fmt(s.robot.max_joint_accel) << "\n";
  o << "  gripper: " << fmt(s.robot.gripper) << "\n";
  o << "balloon:\n";
  o << "  radius: " << fmt(s.balloon.radius) << "\n";
  if (s.balloon.start) {
    const Vec4& z = *s.balloon.start;
    o << "  start: [" << fmt(z[0]) << ", " << fmt(z[1]) << ", " << fmt(z[2]) << ", " << fmt(z[3])
      << "]\n";
  } else {
    o << "  start: random\n";
  }
  o << "  restitution: " << fmt(s.balloon.restitution) << "\n";
  o << "observation: {noise: " << fmt(s.observation_noise);
  // Only when not the default, likewise.
  if (s.measures != Measurement::kState)
    o << ", measures: " << name_of(kMeasurementNames, s.measures);
  if (s.observation_dropout != 0.0) o << ", dropout: " << fmt(s.observation_dropout);
  if (s.observation_occlusion) o << ", occlusion: true";
  o << "}\n";
  o << "catch_radius: " << fmt(s.catch_radius) << "\n";
  const ContactMatrix& c = s.contacts;
  o << "contacts:\n";
  for (const ContactPairName& p : kContactPairs) o << "  " << p.name << ": " << boolean_text(c[p.pair]) << "\n";
  return o.str();
}

}  // namespace bc
