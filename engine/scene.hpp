#pragma once
// A scene: everything that defines an episode's world, as loaded from assets/scenes/*.yaml.
// Every field mirrors one key of the file format (docs/scene-format.md); units in the comments.
#include <optional>
#include <string>
#include <vector>

#include "engine/contact_pair.hpp"
#include "planning/model/balloon_map.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/model/sensor.hpp"
#include "planning/model/types.hpp"
#include "planning/model/wind_field.hpp"

namespace bc {

struct WindSpec {
  Vec2 center = Vec2(3.0, 3.0);  // m
  double phi = -1.0;             // true wind strength; its sign sets the direction of rotation
  double phi_noise = 0.2;        // the robot is told phi + N(0, (phi_noise |phi|)^2)
  double w_circular = 1.0;
  double w_central = 1.2;
  double w_obstacles = 1.2;
  double friction = 0.3;         // mu
  FrictionLaw friction_law = FrictionLaw::kPaper;
  double turbulence = 0.0;       // sigma_w, m/s per sqrt(s), on the true balloon only
  double softening = 1.0e-4;     // m^2
};

// The farthest the world's physics (Box2D's b2_maxTranslation) moves a body in one tick, m: it
// clamps a faster body without a word, so a fixed start may not be faster than this over dt.
// engine/world.cpp checks that the two agree.
inline constexpr double kMaxStepTravel = 2.0;

struct BalloonSpec {
  double radius = 0.125;           // m
  std::optional<Vec4> start;       // fixed [x, y, vx, vy], speed at most kMaxStepTravel / dt; empty means `random`
  double restitution = 0.5;        // with obstacles and walls
};

// Which pairs of bodies collide (the scene's `contacts` key; all true by default).
struct ContactMatrix {
  bool base_obstacle = true;
  bool base_wall = true;
  bool base_balloon = true;
  bool link_balloon = true;
  bool balloon_obstacle = true;
  bool balloon_wall = true;

  bool& operator[](ContactPair p) { return contact_pair_member(*this, p); }
  bool operator[](ContactPair p) const { return contact_pair_member(*this, p); }
};

struct Scene {
  std::string name = "unnamed";
  std::string source;             // the file it was loaded from, for messages; empty if built in code
  double dt = 0.1;                // s per tick
  double duration = 8.0;          // s
  Vec2 world_size = Vec2(6.0, 6.0);
  WindSpec wind;
  std::vector<Rect> obstacles;
  RobotParams robot;
  BalloonSpec balloon;
  double observation_noise = 0.2;  // sigma = noise * |p_base - p_balloon|
  Measurement measures = Measurement::kState;  // what the sensor observes of the balloon
  // A sensor that can lose the balloon (World::observe); tick 0 always observes, so that a filter
  // can start. Both off by default: the paper's sensor sees the balloon every tick.
  double observation_dropout = 0.0;    // probability, per tick, that the observation is missing
  bool observation_occlusion = false;  // no observation while an obstacle blocks the base's sight
  double catch_radius = 0.3;       // m
  ContactMatrix contacts;

  // T: the number of ticks of an episode.
  int ticks() const;
};

// The paper's scene (assets/scenes/paper.yaml), built in code for tests and benchmarks.
Scene paper_scene();

// The pieces of the scene that the robot's model uses. The field holds no obstacles: the wind
// disperses from the scene's obstacles, which make_balloon_map puts in the map.
WindField make_wind_field(const Scene& scene);
BalloonMap make_balloon_map(const Scene& scene);

}  // namespace bc
