// The ground-truth world on Box2D 2.4.1 (docs/engine.md). Box2D stays inside this file: the
// header is a pimpl.
//
// One stage (walls, obstacles, balloon, and the wind push) is shared by World and BalloonOnlyWorld,
// so that the oracle's model of the balloon is the truth's own code, not a copy of it.
#include "engine/world.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/line_of_sight.hpp"
#include "planning/model/differential_arm.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/model/rng.hpp"
#include "planning/model/robot_model.hpp"
#include "planning/model/robot_state.hpp"
#include "planning/model/wind_field.hpp"

// Box2D 2.4 times the phases of every b2World::Step with b2Timer (gettimeofday, about twenty reads a
// step) for b2World::GetProfile(), which nothing here reads. On a virtual machine those reads were a
// quarter of a world step (docs/benchmarks.md). These definitions stand in for libbox2d's: its calls
// to b2Timer go through the PLT, and the dynamic linker binds them to the program's definition
// first. They are here, in the file every program with a World links, so that the linker takes
// them; a Box2D that bound the calls itself would time its steps as before, with the same results.
b2Timer::b2Timer() : m_start_sec(0), m_start_usec(0) {}
void b2Timer::Reset() {}
float b2Timer::GetMilliseconds() const { return 0.0f; }

static_assert(bc::kMaxStepTravel == b2_maxTranslation, "the scene's bound on a start is Box2D's step");

namespace bc {

int ContactCounts::total() const {
  int n = 0;
  for (const ContactPairName& p : kContactPairs) n += (*this)[p.pair];
  return n;
}

ContactCounts& ContactCounts::operator+=(const ContactCounts& o) {
  for (const ContactPairName& p : kContactPairs) (*this)[p.pair] += o[p.pair];
  return *this;
}

namespace {

// Box2D's solver iterations per step: its documented defaults. Contacts here are single circles
// against boxes, which converge in far fewer.
constexpr int kVelocityIterations = 8;
constexpr int kPositionIterations = 3;

// The balloon's mass is set, not derived from a density, so that Box2D's v += dt * (1/m) * F with
// F = m a adds exactly dt * a in float: the only difference from a double-precision integration of
// the field is then float storage. Only the mass ratio to the base matters physically.
constexpr float kBalloonMass = 1.0f;    // kg
// The base is driven by velocity each tick; heavy, so that a balloon barely dents its motion.
constexpr float kBaseMass = 1000.0f;    // kg, >= 1000 x the balloon's
// Walls are boxes this thick outside the world rectangle (a thick box pushes an intruder back in,
// an edge could push it out).
constexpr double kWallThickness = 1.0;  // m
// Box2D polygons carry a skin of b2_polygonRadius (0.01 m) around their core. Cores are shrunk by
// it, so the collision surface is the scene's rectangle, as in the robot's map of the world.
constexpr double kSkin = b2_polygonRadius;
// A base near a wall or obstacle that strays this far from its commanded position was moved by it.
// Float storage alone strays up to 2e-6 m at 20 m from the origin; a contact moves it by millimetres.
constexpr double kBaseDeviation = 1.0e-5;  // m

// Collision categories; which pairs collide comes from the scene's contact matrix.
enum Category : std::uint16_t {
  kWall = 1u << 0,
  kObstacle = 1u << 1,
  kBase = 1u << 2,
  kLink = 1u << 3,
  kBalloon = 1u << 4,
};

struct Masks {
  std::uint16_t wall = 0, obstacle = 0, base = 0, link = 0, balloon = 0;
};

// Box2D collides two fixtures when each one's mask holds the other's category, so every pair is
// set on both sides. The arm never meets walls, obstacles or the base.
Masks collision_masks(const ContactMatrix& c) {
  Masks m;
  auto pair = [](std::uint16_t& a, std::uint16_t cat_a, std::uint16_t& b, std::uint16_t cat_b,
                 bool on) {
    if (!on) return;
    a |= cat_b;
    b |= cat_a;
  };
  pair(m.base, kBase, m.obstacle, kObstacle, c.base_obstacle);
  pair(m.base, kBase, m.wall, kWall, c.base_wall);
  pair(m.base, kBase, m.balloon, kBalloon, c.base_balloon);
  pair(m.link, kLink, m.balloon, kBalloon, c.link_balloon);
  pair(m.balloon, kBalloon, m.obstacle, kObstacle, c.balloon_obstacle);
  pair(m.balloon, kBalloon, m.wall, kWall, c.balloon_wall);
  return m;
}

b2Filter make_filter(std::uint16_t category, std::uint16_t mask) {
  b2Filter f;
  f.categoryBits = category;
  f.maskBits = mask;
  f.groupIndex = 0;
  return f;
}

b2Vec2 to_b2(const Vec2& v) { return b2Vec2(static_cast<float>(v.x()), static_cast<float>(v.y())); }
Vec2 from_b2(const b2Vec2& v) { return Vec2(static_cast<double>(v.x), static_cast<double>(v.y)); }

// A box core for a rectangle of half extents h, shrunk by the skin (a rectangle thinner than two
// skins keeps a quarter of its half extent and is thus slightly fattened).
b2PolygonShape skinned_box(const Vec2& half, const Vec2& center_offset) {
  const double hx = std::max(half.x() - kSkin, 0.25 * half.x());
  const double hy = std::max(half.y() - kSkin, 0.25 * half.y());
  b2PolygonShape box;
  box.SetAsBox(static_cast<float>(hx), static_cast<float>(hy), to_b2(center_offset), 0.0f);
  return box;
}

// Records the pair type of every contact that begins; the world tallies them after the step.
// Box2D calls it inside Step, when the world is locked: it must not change anything there.
class ContactRecorder final : public b2ContactListener {
 public:
  void BeginContact(b2Contact* contact) override {
    const unsigned a = contact->GetFixtureA()->GetFilterData().categoryBits;
    const unsigned b = contact->GetFixtureB()->GetFilterData().categoryBits;
    const unsigned both = a | b;
    if (both == (kBase | kObstacle)) ++pending_.base_obstacle;
    else if (both == (kBase | kWall)) ++pending_.base_wall;
    else if (both == (kBase | kBalloon)) ++pending_.base_balloon;
    else if (both == (kLink | kBalloon)) ++pending_.link_balloon;
    else if (both == (kBalloon | kObstacle)) ++pending_.balloon_obstacle;
    else if (both == (kBalloon | kWall)) ++pending_.balloon_wall;
  }

  // The contacts recorded since the last call.
  ContactCounts take() {
    const ContactCounts c = pending_;
    pending_ = ContactCounts{};
    return c;
  }

 private:
  ContactCounts pending_;
};

// The part of the world the balloon lives in: the Box2D world with its walls, obstacles and the
// balloon body, and the wind that pushes it. World adds the robot on top; BalloonOnlyWorld uses it
// alone. Both step the balloon through push_balloon() then step(), so they agree bit for bit as
// long as nothing else touches the balloon.
class BalloonStage {
 public:
  // `listener` (may be null) must outlive the stage.
  BalloonStage(const Scene& scene, b2ContactListener* listener)
      : world_(b2Vec2(0.0f, 0.0f)),
        field_(make_wind_field(scene)),
        obstacles_(scene.obstacles),
        masks_(collision_masks(scene.contacts)),
        dt_(static_cast<float>(scene.dt)),
        balloon_radius_(scene.balloon.radius),
        restitution_(scene.balloon.restitution) {
    // Sleeping would freeze a balloon that the wind has slowed to a stop and wake it a tick late.
    world_.SetAllowSleeping(false);
    world_.SetContactListener(listener);
    add_walls(scene.world_size);
    for (const Rect& r : obstacles_) add_obstacle(r);
    const Vec2 centre = 0.5 * scene.world_size;
    reset_balloon(Vec4(centre.x(), centre.y(), 0.0, 0.0));
  }

  b2World& world() { return world_; }
  const b2Body* balloon() const { return balloon_; }
  const Masks& masks() const { return masks_; }
  float dt() const { return dt_; }

  // Puts the balloon at z as a new body, so that nothing of its past (contacts, warm-starting
  // impulses) carries over: the balloon's future then depends on z alone. Box2D recycles the freed
  // blocks, so this does not allocate once warmed up.
  void reset_balloon(const Vec4& z) {
    if (balloon_ != nullptr) world_.DestroyBody(balloon_);
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position = to_b2(z.head<2>());
    def.linearVelocity = to_b2(z.tail<2>());
    def.linearDamping = 0.0f;  // the wind's friction term is the only drag
    def.angularDamping = 0.0f;
    def.fixedRotation = true;
    def.allowSleep = false;
    balloon_ = world_.CreateBody(&def);

    b2CircleShape circle;
    circle.m_radius = static_cast<float>(balloon_radius_);
    b2FixtureDef fd;
    fd.shape = &circle;
    fd.density = 0.0f;  // the mass is set below
    // No friction and restitution at any speed (Box2D's default threshold is 1 m/s), so that the
    // bounces are the mirror the robot's map of the world assumes.
    fd.friction = 0.0f;
    fd.restitution = static_cast<float>(restitution_);
    fd.restitutionThreshold = 0.0f;
    fd.filter = make_filter(kBalloon, masks_.balloon);
    balloon_->CreateFixture(&fd);
    b2MassData mass;
    mass.mass = kBalloonMass;
    mass.center = b2Vec2(0.0f, 0.0f);
    mass.I = 0.0f;
    balloon_->SetMassData(&mass);
  }

  Vec4 balloon_state() const {
    const b2Vec2 p = balloon_->GetPosition();
    const b2Vec2 v = balloon_->GetLinearVelocity();
    return Vec4(p.x, p.y, v.x, v.y);
  }

  // The wind's force for this tick: F = m a(z) at the body's current state, under wind strength phi.
  void push_balloon(double phi) {
    const Vec2 a = wind_accel(field_, obstacles_, phi, balloon_state());
    balloon_->ApplyForceToCenter(to_b2(static_cast<double>(kBalloonMass) * a), /*wake=*/true);
  }

  // A velocity kick added to the balloon before the step (turbulence).
  void kick_balloon(const Vec2& dv) {
    balloon_->SetLinearVelocity(balloon_->GetLinearVelocity() + to_b2(dv));
  }

  void step() { world_.Step(dt_, kVelocityIterations, kPositionIterations); }

 private:
  void add_walls(const Vec2& size) {
    b2BodyDef def;
    def.type = b2_staticBody;
    b2Body* body = world_.CreateBody(&def);
    const double t = kWallThickness, w = size.x(), h = size.y();
    // Each wall's inner face lies on a border of [0, w] x [0, h]; they overlap at the corners.
    const Vec2 half_side(0.5 * t, 0.5 * h + t), half_floor(0.5 * w + t, 0.5 * t);
    const b2PolygonShape boxes[4] = {
        skinned_box(half_side, Vec2(-0.5 * t, 0.5 * h)),      // left
        skinned_box(half_side, Vec2(w + 0.5 * t, 0.5 * h)),   // right
        skinned_box(half_floor, Vec2(0.5 * w, -0.5 * t)),     // bottom
        skinned_box(half_floor, Vec2(0.5 * w, h + 0.5 * t)),  // top
    };
    for (const b2PolygonShape& box : boxes) {
      b2FixtureDef fd;
      fd.shape = &box;
      fd.friction = 0.0f;
      fd.restitution = 0.0f;  // Box2D takes the larger of the pair: the balloon's
      fd.filter = make_filter(kWall, masks_.wall);
      body->CreateFixture(&fd);
    }
  }

  void add_obstacle(const Rect& r) {
    b2BodyDef def;
    def.type = b2_staticBody;
    def.position = to_b2(r.center);
    b2Body* body = world_.CreateBody(&def);
    const b2PolygonShape box = skinned_box(0.5 * r.size, Vec2::Zero());
    b2FixtureDef fd;
    fd.shape = &box;
    fd.friction = 0.0f;
    fd.restitution = 0.0f;
    fd.filter = make_filter(kObstacle, masks_.obstacle);
    body->CreateFixture(&fd);
  }

  b2World world_;
  WindField field_;
  std::vector<Rect> obstacles_;  // the scene's: Box2D bodies, and the sources the wind disperses from
  Masks masks_;
  float dt_;
  double balloon_radius_;
  double restitution_;
  b2Body* balloon_ = nullptr;
};

// FNV-1a, 64 bit, over raw bytes: a bit-level fingerprint of the state.
class Fnv1a {
 public:
  template <typename T>
  void add(const T& value) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    for (unsigned char b : bytes) {
      h_ ^= b;
      h_ *= 0x100000001B3ULL;
    }
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xCBF29CE484222325ULL;
};

void hash_body(Fnv1a& h, const b2Body* b) {
  const b2Vec2 p = b->GetPosition(), v = b->GetLinearVelocity();
  h.add(p.x);
  h.add(p.y);
  h.add(b->GetAngle());
  h.add(v.x);
  h.add(v.y);
  h.add(b->GetAngularVelocity());
}

// Distance from p to the closest point of r (0 inside it).
double rect_distance(const Vec2& p, const Rect& r) {
  const double dx = std::max(std::abs(p.x() - r.center.x()) - 0.5 * r.size.x(), 0.0);
  const double dy = std::max(std::abs(p.y() - r.center.y()) - 0.5 * r.size.y(), 0.0);
  return std::hypot(dx, dy);
}

}  // namespace

Vec4 draw_balloon_start(const Scene& scene, std::uint64_t seed) {
  if (scene.balloon.start) return *scene.balloon.start;
  constexpr double kMargin = 0.5;          // m from each wall
  constexpr double kObstacleClear = 0.6;   // m from each obstacle centre
  constexpr double kBaseClear = 1.0;       // m from the robot base
  constexpr double kSpeedSigma = 0.2;      // m/s per axis
  constexpr int kMaxTries = 100000;
  const Vec2 size = scene.world_size;
  if (!(size.x() > 2.0 * kMargin && size.y() > 2.0 * kMargin)) {
    throw std::invalid_argument("draw_balloon_start: the world is too small for a random start");
  }
  Rng rng(seed, Stream::kStart);
  for (int i = 0; i < kMaxTries; ++i) {
    // One draw per statement: a call's arguments are evaluated in an unspecified order (g++ took y
    // first, clang x), and the same seed must give the same start with any compiler.
    const double py = rng.uniform(kMargin, size.y() - kMargin);
    const double px = rng.uniform(kMargin, size.x() - kMargin);
    const Vec2 p(px, py);
    bool ok = (p - scene.robot.base).norm() >= kBaseClear;
    for (const Rect& r : scene.obstacles) {
      ok = ok && (p - r.center).norm() >= kObstacleClear && rect_distance(p, r) >= scene.balloon.radius;
    }
    if (!ok) continue;
    const double vx = rng.normal(0.0, kSpeedSigma);
    const double vy = rng.normal(0.0, kSpeedSigma);
    return Vec4(p.x(), p.y(), vx, vy);
  }
  throw std::invalid_argument("draw_balloon_start: no free start position in scene '" + scene.name +
                              "'");
}

// ---------------------------------------------------------------------------------------------
// World

struct World::Impl {
  Impl(const Scene& s, std::uint64_t sd)
      : scene(s),
        seed(sd),
        observation_rng(sd, Stream::kObservation),
        dropout_rng(sd, Stream::kDropout),
        turbulence_rng(sd, Stream::kTurbulence),
        stage(s, &recorder),
        holonomic_arm(s.robot, s.dt),
        differential_arm(s.robot, s.dt),
        x(robot_start(s.robot)) {
    if (!(s.dt > 0.0) || s.ticks() < 1) throw std::invalid_argument("World: dt and duration must be > 0");
    Rng phi_rng(sd, Stream::kPhiTold);
    phi_told = phi_rng.normal(s.wind.phi, s.wind.phi_noise * std::abs(s.wind.phi));
    stage.reset_balloon(draw_balloon_start(s, sd));
    make_robot();
    place_robot();
    restart_catch();
  }

  void make_robot() {
    const Masks& m = stage.masks();
    b2World& w = stage.world();

    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.fixedRotation = true;
    def.allowSleep = false;
    def.linearDamping = 0.0f;
    base = w.CreateBody(&def);
    b2CircleShape circle;
    circle.m_radius = static_cast<float>(scene.robot.base_radius);
    b2FixtureDef fd;
    fd.shape = &circle;
    fd.density = 0.0f;
    fd.friction = 0.0f;   // it slides along what stops it
    fd.restitution = 0.0f;
    fd.filter = make_filter(kBase, m.base);
    base->CreateFixture(&fd);
    b2MassData mass;
    mass.mass = kBaseMass;
    mass.center = b2Vec2(0.0f, 0.0f);
    mass.I = 0.0f;
    base->SetMassData(&mass);

    // Each link's body origin is its proximal joint and its angle the link's absolute angle, so a
    // kinematic velocity (joint displacement / dt, angle change / dt) carries it to the next pose.
    for (int i = 0; i < 2; ++i) {
      b2BodyDef ld;
      ld.type = b2_kinematicBody;
      ld.allowSleep = false;
      b2Body* link = w.CreateBody(&ld);
      // Link 2 stops short of the tip by the gripper's length (RobotParams::gripper).
      const double len = i == 0 ? scene.robot.links[i]
                                : std::max(scene.robot.links[i] - scene.robot.gripper, 2.0 * kLinkWidth);
      const b2PolygonShape box =
          skinned_box(Vec2(0.5 * len, 0.5 * kLinkWidth), Vec2(0.5 * len, 0.0));
      b2FixtureDef lf;
      lf.shape = &box;
      lf.density = 0.0f;
      lf.friction = 0.0f;
      lf.restitution = 0.0f;
      lf.filter = make_filter(kLink, m.link);
      link->CreateFixture(&lf);
      links[i] = link;
    }
  }

  // Bodies to the exact pose and velocity of x.
  void place_robot() {
    if (differential()) {
      place_base(differential_arm, DifferentialArm::State(x));
    } else {
      place_base(holonomic_arm, Vec8(x));
    }
    snap_links();
  }

  // The base body at the state's position and velocity. A differential base's body also turns to
  // its heading (a circle: nothing collides differently; the body shows what the state says).
  template <class Robot>
  void place_base(const Robot& model, const typename Robot::State& s) {
    base->SetTransform(to_b2(model.base(s)), static_cast<float>(model.heading(s)));
    base->SetLinearVelocity(to_b2(model.base_velocity(s)));
  }

  void snap_links() {
    const RobotPose p = robot_pose(scene.robot, x);
    const Vec2 joint[2] = {p.base, p.elbow};
    for (int i = 0; i < 2; ++i) links[i]->SetTransform(to_b2(joint[i]), static_cast<float>(p.link_angle[i]));
  }

  bool differential() const { return scene.robot.drive == Drive::kDifferential; }

  // Whether a wall or an obstacle moved the base in the last step. A static contact that touches
  // counts; so does one merely near (AABBs overlapping) if the base strayed from its command.
  bool base_blocked(const Vec2& p_pred) const {
    bool near_static = false;
    for (const b2ContactEdge* e = base->GetContactList(); e != nullptr; e = e->next) {
      const b2Contact* c = e->contact;
      const unsigned cats =
          c->GetFixtureA()->GetFilterData().categoryBits | c->GetFixtureB()->GetFilterData().categoryBits;
      if ((cats & (kWall | kObstacle)) == 0) continue;
      if (c->IsTouching()) return true;
      near_static = true;
    }
    return near_static && (from_b2(base->GetPosition()) - p_pred).norm() > kBaseDeviation;
  }

  // The velocity the base body is driven with over a tick from s to the model's next state: the
  // holonomic base's next velocity (semi-implicit: p' = p + dt v'); the differential base's
  // displacement over the tick, (p' - p) / dt, along the heading at the middle of its turn.
  static Vec2 drive_velocity(const HolonomicArm& m, const Vec8&, const Vec8& next) { return m.base_velocity(next); }
  static Vec2 drive_velocity(const DifferentialArm& m, const DifferentialArm::State& s,
                             const DifferentialArm::State& next) {
    return (next.head<2>() - s.head<2>()) / m.dt();
  }

  // After a wall or an obstacle moved the base: the state's base velocity from the body's. The
  // holonomic base takes it whole. The differential base's wheels do not slip sideways: its forward
  // speed is the body's velocity along the direction it was driven this tick (so that a contact
  // that does not slow it leaves the model's speed), and its heading and turn rate stay the model's.
  static void take_body_velocity(const HolonomicArm&, const Vec8&, Vec8& next, const Vec2& v) {
    next.segment<2>(rx::kBaseVx) = v;
  }
  static void take_body_velocity(const DifferentialArm& m, const DifferentialArm::State& s,
                                 DifferentialArm::State& next, const Vec2& v) {
    const double psi_m = s[dx::kHeading] + 0.5 * m.dt() * next[dx::kTurnRate];
    next[dx::kSpeed] = v.dot(Vec2(std::cos(psi_m), std::sin(psi_m)));
  }

  void step(const Eigen::Vector4d& u_raw) {
    if (tick >= scene.ticks()) throw std::logic_error("World::step: the episode has ended");
    if (differential()) {
      step_robot(differential_arm, u_raw);
    } else {
      step_robot(holonomic_arm, u_raw);
    }
    // Box2D holds the balloon in floats: a force beyond their range is infinite at once.
    const Vec4 b = stage.balloon_state();
    if (!b.allFinite() || !x.allFinite()) {
      throw SimulationError("tick " + std::to_string(tick + 1) + ": the " + (b.allFinite() ? "robot" : "balloon") +
                            "'s state is no longer finite (the scene's wind, friction or turbulence is too strong "
                            "for its dt)");
    }

    last_contacts = recorder.take();
    contacts += last_contacts;
    ++tick;
    check_catch();
  }

  // The robot's part of a tick around the Box2D step (step_balloon_and_world).
  template <class Robot>
  void step_robot(const Robot& model, const Eigen::Vector4d& u_raw) {
    using State = typename Robot::State;
    const double dt = scene.dt;
    const State now = x;
    const State pred = model.step(now, model.clamp(u_raw));

    // Robot: the base by velocity (Box2D stops it at walls and obstacles), the links kinematically
    // from the current pose to the predicted one.
    base->SetLinearVelocity(to_b2(drive_velocity(model, now, pred)));
    const RobotPose a = robot_pose(scene.robot, now), b = robot_pose(scene.robot, pred);
    const Vec2 joint_a[2] = {a.base, a.elbow}, joint_b[2] = {b.base, b.elbow};
    for (int i = 0; i < 2; ++i) {
      links[i]->SetLinearVelocity(to_b2((joint_b[i] - joint_a[i]) / dt));
      links[i]->SetAngularVelocity(static_cast<float>((b.link_angle[i] - a.link_angle[i]) / dt));
    }

    step_balloon_and_world();

    State next = pred;
    if (base_blocked(model.base(pred))) {
      next.template head<2>() = from_b2(base->GetPosition());
      take_body_velocity(model, now, next, from_b2(base->GetLinearVelocity()));
    } else {
      // Free space: the model's state exactly, so that float rounding does not accumulate.
      place_base(model, next);
    }
    x = next;
    snap_links();
  }

  // The balloon's push and kick, then the Box2D step of everything.
  void step_balloon_and_world() {
    // Balloon: the force from its state before the kick, then the kick.
    stage.push_balloon(scene.wind.phi);
    const double sigma_w = scene.wind.turbulence;
    if (sigma_w > 0.0) {
      const double s = sigma_w * std::sqrt(scene.dt);
      const double kx = turbulence_rng.normal(0.0, s);
      const double ky = turbulence_rng.normal(0.0, s);
      stage.kick_balloon(Vec2(kx, ky));
    }
    stage.step();
  }

  Vec2 end_effector() const { return robot_pose(scene.robot, x).end_effector; }

  double distance() const { return (end_effector() - stage.balloon_state().head<2>()).norm(); }

  void check_catch() {
    if (!caught_at && distance() <= scene.catch_radius) caught_at = tick;
  }

  // After a test hook moved a body: the episode's record starts again from this tick.
  void restart_catch() {
    caught_at.reset();
    last_contacts = ContactCounts{};
    contacts = ContactCounts{};
    check_catch();
  }

  Scene scene;
  std::uint64_t seed;
  Rng observation_rng;
  Rng dropout_rng;
  Rng turbulence_rng;
  double phi_told = 0.0;
  ContactRecorder recorder;  // declared before the stage: it must outlive the b2World
  BalloonStage stage;
  b2Body* base = nullptr;
  b2Body* links[2] = {nullptr, nullptr};
  // The models of both drives (small, cheap): the scene's drive says which one moves the robot.
  HolonomicArm holonomic_arm;
  DifferentialArm differential_arm;
  RobotState x;  // of the drive's size
  int tick = 0;
  std::optional<int> caught_at;
  ContactCounts last_contacts;
  ContactCounts contacts;
};

World::World(const Scene& scene, std::uint64_t seed) : impl_(std::make_unique<Impl>(scene, seed)) {}
World::~World() = default;

const Scene& World::scene() const { return impl_->scene; }
std::uint64_t World::seed() const { return impl_->seed; }
int World::tick() const { return impl_->tick; }
int World::ticks() const { return impl_->scene.ticks(); }
bool World::done() const { return impl_->tick >= impl_->scene.ticks(); }

Vec4 World::balloon() const { return impl_->stage.balloon_state(); }
RobotState World::robot() const { return impl_->x; }
Vec2 World::end_effector() const { return impl_->end_effector(); }
double World::phi_true() const { return impl_->scene.wind.phi; }
double World::phi_told() const { return impl_->phi_told; }

double World::observation_sigma() const {
  const Vec2 p_balloon = impl_->stage.balloon_state().head<2>();
  return impl_->scene.observation_noise * (impl_->x.head<2>() - p_balloon).norm();
}

Observation World::observe() {
  const Scene& s = impl_->scene;
  const double sigma = observation_sigma();
  const Vec4 z = balloon();
  Observation out;
  Vec4& o = out.o;
  o = z;
  for (int i = 0; i < 4; ++i) o[i] += sigma * impl_->observation_rng.normal();
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  // A position-only sensor: the velocities' draws are still taken, so that the positions' noise is
  // the same as with the full state's sensor for the same seed.
  if (s.measures == Measurement::kPosition) o[2] = o[3] = kNan;
  const bool dropped = impl_->dropout_rng.uniform() < s.observation_dropout;
  if (impl_->tick > 0) {
    if (s.observation_occlusion && sight_blocked(impl_->x.head<2>(), z.head<2>(), s.obstacles)) {
      out.lost = ObservationLoss::kOcclusion;
    } else if (dropped) {
      out.lost = ObservationLoss::kDropout;
    }
  }
  if (!out.observed()) o.setConstant(kNan);
  return out;
}

void World::step(const Eigen::Vector4d& u) { impl_->step(u); }

std::optional<std::string> redraw_problem(const NoiseRedraw& redraw, int ticks) {
  if (redraw.tick < 0 || redraw.tick >= ticks)
    return "tick " + std::to_string(redraw.tick) + " is not within the scene's ticks 0.." + std::to_string(ticks - 1);
  if (redraw.draw < 1) return "draw 0 is the seed's own noise (expected a draw of 1 or more)";
  return std::nullopt;
}

void World::redraw_noise(std::uint64_t draw) {
  Impl& w = *impl_;
  w.observation_rng = Rng(w.seed, Stream::kObservation, draw);
  w.dropout_rng = Rng(w.seed, Stream::kDropout, draw);
  w.turbulence_rng = Rng(w.seed, Stream::kTurbulence, draw);
}

double World::distance() const { return impl_->distance(); }
std::optional<int> World::caught_at() const { return impl_->caught_at; }
const ContactCounts& World::last_contacts() const { return impl_->last_contacts; }
const ContactCounts& World::contacts() const { return impl_->contacts; }

std::uint64_t World::state_hash() const {
  Fnv1a h;
  hash_body(h, impl_->stage.balloon());
  hash_body(h, impl_->base);
  hash_body(h, impl_->links[0]);
  hash_body(h, impl_->links[1]);
  for (Eigen::Index i = 0; i < impl_->x.size(); ++i) h.add(impl_->x[i]);
  h.add(impl_->tick);
  return h.value();
}

void World::set_balloon(const Vec4& z) {
  impl_->stage.reset_balloon(z);
  impl_->restart_catch();
}

void World::set_robot(const RobotState& x) {
  const int n = robot_state_size(impl_->scene.robot.drive);
  if (x.size() != n) {
    throw std::invalid_argument("World::set_robot: a state of " + std::to_string(x.size()) + " entries (expected " +
                                std::to_string(n) + " for the scene's drive)");
  }
  impl_->x = x;
  impl_->place_robot();
  impl_->restart_catch();
}

// ---------------------------------------------------------------------------------------------
// BalloonOnlyWorld

struct BalloonOnlyWorld::Impl {
  explicit Impl(const Scene& scene) : stage(scene, nullptr) {}
  BalloonStage stage;
};

BalloonOnlyWorld::BalloonOnlyWorld(const Scene& scene) : impl_(std::make_unique<Impl>(scene)) {}
BalloonOnlyWorld::~BalloonOnlyWorld() = default;

Vec4 BalloonOnlyWorld::rollout(const Vec4& z, double phi, int ticks, std::vector<Vec2>* path) {
  BalloonStage& s = impl_->stage;
  s.reset_balloon(z);
  if (path) {
    path->clear();
    path->push_back(z.head<2>());
  }
  for (int i = 0; i < ticks; ++i) {
    s.push_balloon(phi);
    s.step();
    if (path) path->push_back(s.balloon_state().head<2>());
  }
  return s.balloon_state();
}

}  // namespace bc
