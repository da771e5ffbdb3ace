#include "planning/planners/planner_context.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "planning/planners/planner.hpp"

namespace bc {

PlannerContext::PlannerContext() : phi_told(std::numeric_limits<double>::quiet_NaN()) {
  wind.center = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  map.world_size = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
}

void Belief::clear() {
  std::vector<Vec2> p, e;
  p.swap(particles);
  e.swap(ee_path);
  *this = Belief{};
  p.clear();
  e.clear();
  particles.swap(p);
  ee_path.swap(e);
}

namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

[[noreturn]] void refuse(const std::string& field, double value, const std::string& expected) {
  throw PlannerContextError("planner context: " + field + " = " + num(value) + " (expected " + expected + ")");
}

void positive(const std::string& field, double v, const std::string& unit) {
  if (!(std::isfinite(v) && v > 0.0)) refuse(field, v, "a finite number > 0, " + unit);
}
void non_negative(const std::string& field, double v, const std::string& unit) {
  if (!(std::isfinite(v) && v >= 0.0)) refuse(field, v, "a finite number >= 0, " + unit);
}
void finite(const std::string& field, double v, const std::string& meaning) {
  if (!std::isfinite(v)) refuse(field, v, meaning);
}

const char* drive_name(Drive d) { return d == Drive::kDifferential ? "differential" : "holonomic"; }

}  // namespace

void check_context(const PlannerContext& c, Drive drive) {
  positive("dt", c.dt, "s per tick");
  if (c.ticks < 1 || c.ticks > 1000000) refuse("ticks", c.ticks, "a whole number of ticks in [1, 1000000]");
  // The map.
  const Vec2& w = c.map.world_size;
  positive("map.world_size[0]", w.x(), "m");
  positive("map.world_size[1]", w.y(), "m");
  positive("map.balloon_radius", c.map.balloon_radius, "m");
  if (!(c.map.restitution >= 0.0 && c.map.restitution <= 1.0)) refuse("map.restitution", c.map.restitution, "a number in [0, 1]");
  for (std::size_t i = 0; i < c.map.obstacles.size(); ++i) {
    const Rect& r = c.map.obstacles[i];
    const std::string f = "map.obstacles[" + std::to_string(i) + "]";
    finite(f + ".center[0]", r.center.x(), "a finite position, m");
    finite(f + ".center[1]", r.center.y(), "a finite position, m");
    positive(f + ".size[0]", r.size.x(), "m");
    positive(f + ".size[1]", r.size.y(), "m");
    for (int k = 0; k < 2; ++k) {
      const double lo = r.center[k] - 0.5 * r.size[k], hi = r.center[k] + 0.5 * r.size[k];
      if (lo < 0.0 || hi > w[k]) {
        refuse(f + ".center[" + std::to_string(k) + "]", r.center[k],
               "the obstacle inside the world [0, " + num(w[k]) + "] m");
      }
    }
  }
  // The wind: its centre and weights (it disperses from the map's obstacles, checked above).
  finite("wind.center[0]", c.wind.center.x(), "the wind field's centre, m (it has no default: the paper's is [3, 3])");
  finite("wind.center[1]", c.wind.center.y(), "the wind field's centre, m (it has no default: the paper's is [3, 3])");
  finite("wind.w_circular", c.wind.w_circular, "a finite weight");
  finite("wind.w_central", c.wind.w_central, "a finite weight, 1/s^2");
  finite("wind.w_obstacles", c.wind.w_obstacles, "a finite weight, m^2/s^2");
  non_negative("wind.friction", c.wind.friction, "1/m");
  positive("wind.softening", c.wind.softening, "m^2");
  // The robot.
  const RobotParams& r = c.robot;
  if (r.drive != drive) {
    throw PlannerContextError(std::string("planner context: robot.drive = ") + drive_name(r.drive) +
                              " (expected " + drive_name(drive) + ", the planner's robot model)");
  }
  positive("robot.base_radius", r.base_radius, "m");
  positive("robot.links[0]", r.links[0], "m");
  positive("robot.links[1]", r.links[1], "m");
  if (!(r.gripper >= 0.0 && r.gripper <= r.links[1])) refuse("robot.gripper", r.gripper, "a length in [0, links[1]], m");
  positive("robot.max_base_accel", r.max_base_accel, "m/s^2");
  positive("robot.max_joint_accel", r.max_joint_accel, "rad/s^2");
  finite("robot.joints[0]", r.joints[0], "a finite angle, rad");
  finite("robot.joints[1]", r.joints[1], "a finite angle, rad");
  if (drive == Drive::kDifferential) {
    finite("robot.heading", r.heading, "a finite angle, rad");
    positive("robot.max_turn_accel", r.max_turn_accel, "rad/s^2");
  }
  for (int k = 0; k < 2; ++k) {
    const double p = r.base[k];
    if (!(p - r.base_radius >= 0.0 && p + r.base_radius <= w[k])) {
      refuse("robot.base[" + std::to_string(k) + "]", p,
             "the base disc inside the world, in [" + num(r.base_radius) + ", " + num(w[k] - r.base_radius) + "] m");
    }
  }
  for (std::size_t i = 0; i < c.map.obstacles.size(); ++i) {
    const Rect& o = c.map.obstacles[i];
    const Vec2 q = (r.base - o.center).cwiseAbs() - 0.5 * o.size;
    const double d = q.maxCoeff() > 0.0 ? q.cwiseMax(0.0).norm() : q.maxCoeff();
    if (d < r.base_radius) {
      throw PlannerContextError("planner context: robot.base = [" + num(r.base.x()) + ", " + num(r.base.y()) +
                                "] (expected the base disc clear of map.obstacles[" + std::to_string(i) + "])");
    }
  }
  // The sensor and the told wind.
  non_negative("observation_noise", c.observation_noise, "sigma per m of distance");
  finite("phi_told", c.phi_told, "the wind strength the robot was told (it has no default: the paper's is about -1)");
  non_negative("phi_noise", c.phi_noise, "the told phi's relative standard deviation");
  non_negative("turbulence", c.turbulence, "m/s per sqrt(s)");
  positive("catch_radius", c.catch_radius, "m");
}

}  // namespace bc
