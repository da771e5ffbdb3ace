#pragma once
// The ground-truth world: Box2D owns the bodies and contacts (walls, obstacles, robot base and links,
// balloon); this class injects the wind force before each Box2D step and reads contacts after it.
// The robot is the scene's drive (robot.drive): the paper's holonomic base or a differential one,
// both carrying the 2-link arm; its state is a RobotState of that drive's size (8 or 9).
// No Box2D type appears here (pimpl), so users of the engine need no Box2D headers.
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/scene.hpp"
#include "planning/model/robot_state.hpp"
#include "planning/model/sensor.hpp"
#include "planning/model/types.hpp"

namespace bc {

// The simulation left the numbers: the balloon's or the robot's state became NaN or infinite (a
// scene whose wind, friction or turbulence is too strong for its dt: the explicit step of the
// quadratic friction diverges). World::step throws it, with a one-line message naming the tick.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Contacts that began, per pair type.
struct ContactCounts {
  int base_obstacle = 0;
  int base_wall = 0;
  int base_balloon = 0;
  int link_balloon = 0;
  int balloon_obstacle = 0;
  int balloon_wall = 0;

  int& operator[](ContactPair p) { return contact_pair_member(*this, p); }
  int operator[](ContactPair p) const { return contact_pair_member(*this, p); }
  int total() const;
  int base_collisions() const { return base_obstacle + base_wall; }
  ContactCounts& operator+=(const ContactCounts& o);
};

// What the sensor gives at one tick.
struct Observation {
  Vec4 o = Vec4::Zero();                          // o(t); NaN throughout when lost
  ObservationLoss lost = ObservationLoss::kNone;  // why there is none, if there is none
  bool observed() const { return lost == ObservationLoss::kNone; }
};

// A what-if of an episode under other noise: the episode as it was up to tick `tick` (its
// observation, belief, plan and command), and from the world's step of that tick on (the kick of
// the turbulence, the observations of the ticks after it) draw `draw` >= 1 of the world's noise
// streams (World::redraw_noise). Draws 1, 2, ... of one seed are independent futures of the same past.
struct NoiseRedraw {
  int tick = 0;
  std::uint64_t draw = 1;
  bool operator==(const NoiseRedraw& o) const { return tick == o.tick && draw == o.draw; }
};

// What is wrong with `redraw` for an episode of `ticks` ticks (a tick outside 0..ticks-1, draw 0),
// as text; nothing when it is right.
std::optional<std::string> redraw_problem(const NoiseRedraw& redraw, int ticks);

class World {
 public:
  // Builds the scene's world. The balloon's start (if `random`), the observation noise, the
  // observation's dropout, the turbulence and phi_told each come from their own stream of `seed`.
  World(const Scene& scene, std::uint64_t seed);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const Scene& scene() const;
  std::uint64_t seed() const;
  int tick() const;             // ticks stepped so far, 0..T
  int ticks() const;            // T
  bool done() const;            // tick() == T

  Vec4 balloon() const;         // true z = [x, y, vx, vy]
  RobotState robot() const;     // x: HolonomicArm's 8 entries or DifferentialArm's 9, by the scene's drive
  Vec2 end_effector() const;    // FK_E(x)
  double phi_true() const;
  double phi_told() const;      // drawn once at construction

  // o = z + N(0, sigma^2 I4), sigma = noise * |p_base - p_balloon|, from the observation stream;
  // with a position-only sensor (Scene::measures) the velocities are NaN. From tick 1 on the
  // observation may be lost: to occlusion (Scene::observation_occlusion: an obstacle crosses the
  // segment between the base's and the balloon's centres, line_of_sight.hpp), or else to dropout
  // (one uniform draw of the dropout stream per call, below Scene::observation_dropout). A lost
  // observation's o is NaN throughout. Tick 0 is always observed, so that a filter can start.
  // Every call takes the same draws whether or not the observation is lost (four normals, one
  // uniform), so that losing some ticks changes no other tick's noise. Call once per tick, before
  // step().
  Observation observe();
  // Observation noise standard deviation at the current state.
  double observation_sigma() const;

  // One tick: clamps u to the drive's limits, drives the robot, applies the wind force (and
  // turbulence) to the balloon, steps Box2D by dt, counts the contacts that began and checks the
  // catch. u is [ax, ay, ddtheta1, ddtheta2] for a holonomic base, [a, alpha, ddtheta1, ddtheta2]
  // (forward and turning accelerations) for a differential one.
  void step(const Eigen::Vector4d& u);

  // The distance from the end effector to the balloon centre now, d(tick()).
  double distance() const;
  // The first tick (0..T) with d <= catch_radius, if any.
  std::optional<int> caught_at() const;
  // Contacts that began during the last step, and since the start.
  const ContactCounts& last_contacts() const;
  const ContactCounts& contacts() const;

  // A hash of the full simulated state (bodies' floats, robot state, tick), for determinism tests.
  std::uint64_t state_hash() const;

  // From now on the turbulence, the observation noise and the dropout come from draw `draw` of
  // their streams (Rng(seed, stream, draw)): the same episode up to here, under other noise after
  // it. The balloon's start and phi_told, drawn at construction, stay. Draw 0 restarts the
  // original streams from their beginning, so it is no continuation of the original episode.
  void redraw_noise(std::uint64_t draw);

  // Test hooks: put the balloon or the robot in a given state (zero contacts, tick unchanged).
  // set_robot throws std::invalid_argument for a state whose size is not the drive's.
  void set_balloon(const Vec4& z);
  void set_robot(const RobotState& x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The balloon alone in the scene's walls and obstacles, stepped by the same Box2D code and wind as
// the World (no robot, no turbulence): the oracle's exact model of the future.
class BalloonOnlyWorld {
 public:
  explicit BalloonOnlyWorld(const Scene& scene);
  ~BalloonOnlyWorld();
  BalloonOnlyWorld(const BalloonOnlyWorld&) = delete;
  BalloonOnlyWorld& operator=(const BalloonOnlyWorld&) = delete;

  // The balloon's state after `ticks` ticks from z under wind strength phi; with `path`, also its
  // positions at ticks 0..ticks (ticks + 1 points, z's first).
  Vec4 rollout(const Vec4& z, double phi, int ticks, std::vector<Vec2>* path = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The balloon's random start (`start: random`): position uniform in [0.5, size - 0.5] per axis,
// rejecting points within 0.6 m of an obstacle centre or 1.0 m of the robot base, and points where
// the balloon would overlap an obstacle (which 0.6 m from the centre of an obstacle larger than the
// paper's 0.4 m squares does not rule out); each velocity
// component N(0, 0.2^2). Uses the start stream of `seed`.
Vec4 draw_balloon_start(const Scene& scene, std::uint64_t seed);

}  // namespace bc
