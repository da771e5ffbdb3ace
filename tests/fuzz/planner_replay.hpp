#pragma once
// The planning library's public interface driven by bytes: the input format of the fuzz_planner target
// and the replay that checks its property, shared by the fuzzer, its seed writer and the regression
// tests that replay the inputs it found (tests/planners/test_fuzz_planner_inputs.cpp).
//
// From the bytes: a planner of the registry, a drive (HolonomicArm or DifferentialArm), up to four
// settings of planner_parameters() within their ranges, every field of a PlannerContext (the robot's
// and the map's too, each finite or not, in range or not) and up to kMaxInputs PlannerInputs (observations,
// robot states, the oracle's truth; ticks in order or not). The property: make_planner and reset
// either refuse with a PlannerContextError of one line naming the field, or every plan returns a
// finite command within the robot's limits. Anything else (another exception, a rollout asked for
// more ticks than the episode has, a crash, a sanitizer report, a hang) is a failure.
//
// The format is what ByteReader reads, field by field in the order of visit_case: one selector byte
// per number, which either keeps the base value (a zero byte, or the end of the input), sets a value
// that often breaks arithmetic (NaN, +-Inf, 0, -0, +-1e300, 1e-300, the smallest denormal, +-DBL_MAX),
// perturbs the base value or reads the raw bytes of a new one. The base is the paper's scene, so short
// inputs are valid contexts. ByteWriter writes every field raw: the seeds (planner_seeds.cpp).
//
// One input's run stays short: a valid tick count is reduced to 1..kMaxTicks (a count outside
// [1, 1000000] is kept, to be refused), the predictor has at most 64 particles and the iteration
// counts are at most 16 (the settings' ranges allow thousands); the settings start from the release's
// with 16 particles and 5 iterations a tick in the end phase (instead of 300 and 30).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "planning/model/balloon_model.hpp"
#include "planning/model/differential_arm.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/planners/registry.hpp"

namespace bc::fuzz {

constexpr int kMaxTicks = 8;          // valid tick counts are reduced to 1..kMaxTicks
constexpr int kMaxInputs = 6;         // plan calls per input
constexpr int kMaxOverrides = 4;      // settings changed per input
constexpr int kMaxObstacles = 8;
constexpr double kMaxCount = 16.0;    // cap on whole-number settings (iterations, restarts, end ticks)
constexpr double kMaxParticles = 64.0;

// Reads the format. Past the end every byte is 0: every field keeps its base value.
class ByteReader {
 public:
  static constexpr bool kReading = true;
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  void byte(std::uint8_t& b) { b = pos_ < size_ ? data_[pos_++] : 0; }
  void real(double& v) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::uint8_t s;
    byte(s);
    switch (s % 16) {
      case 0: break;  // keep
      case 1: v = raw<double>(); break;
      case 2: v = std::numeric_limits<double>::quiet_NaN(); break;
      case 3: v = kInf; break;
      case 4: v = -kInf; break;
      case 5: v = 0.0; break;
      case 6: v = -0.0; break;
      case 7: v = 1e300; break;
      case 8: v = -1e300; break;
      case 9: v = 1e-300; break;
      case 10: v = std::numeric_limits<double>::denorm_min(); break;
      case 11: v = (s & 16) ? std::numeric_limits<double>::max() : -std::numeric_limits<double>::max(); break;
      case 12: v = -v; break;
      case 13: v = std::ldexp(v, static_cast<std::int8_t>(next())); break;  // times 2^k, k in [-128, 127]
      case 14: v = static_cast<std::int8_t>(next()) / 16.0; break;           // a small value, steps of 1/16
      default: v += static_cast<std::int8_t>(next()) / 64.0; break;          // a nudge of the base value
    }
  }
  void integer(int& v) {
    std::uint8_t s;
    byte(s);
    switch (s % 8) {
      case 0: break;
      case 1: v = raw<std::int32_t>(); break;
      case 2: v = std::numeric_limits<int>::min(); break;
      case 3: v = std::numeric_limits<int>::max(); break;
      case 4: v = -1; break;
      case 5: v = 0; break;
      default: v = static_cast<int>(static_cast<std::int64_t>(v) + static_cast<std::int8_t>(next())); break;
    }
  }
  void u64(std::uint64_t& v) {
    std::uint8_t s;
    byte(s);
    if (s % 2) v = raw<std::uint64_t>();
  }
  // 0 keeps b, else odd false, even true.
  void flag(bool& b) {
    std::uint8_t s;
    byte(s);
    if (s) b = s % 2 == 0;
  }
  // 0 keeps e, else one of its `count` values.
  template <class E>
  void choice(E& e, int count) {
    std::uint8_t s;
    byte(s);
    if (s) e = static_cast<E>((s - 1) % count);
  }
  // 0 keeps n, else (s - 1) % (max + 1).
  void count(int& n, int max) {
    std::uint8_t s;
    byte(s);
    if (s) n = (s - 1) % (max + 1);
  }

 private:
  std::uint8_t next() {
    std::uint8_t b;
    byte(b);
    return b;
  }
  template <class T>
  T raw() {
    unsigned char bytes[sizeof(T)] = {};
    for (unsigned char& b : bytes) b = next();
    T v;
    std::memcpy(&v, bytes, sizeof v);
    return v;
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// Writes the format: every number raw, so that reading it back gives the same value.
class ByteWriter {
 public:
  static constexpr bool kReading = false;
  void byte(std::uint8_t& b) { out.push_back(b); }
  void real(double& v) { put(1, v); }
  void integer(int& v) { put(1, static_cast<std::int32_t>(v)); }
  void u64(std::uint64_t& v) { put(1, v); }
  void flag(bool& b) { out.push_back(b ? 2 : 1); }
  template <class E>
  void choice(E& e, int) {
    out.push_back(static_cast<std::uint8_t>(static_cast<int>(e) + 1));
  }
  void count(int& n, int) { out.push_back(static_cast<std::uint8_t>(n + 1)); }
  std::vector<std::uint8_t> out;

 private:
  template <class T>
  void put(std::uint8_t selector, const T& v) {
    out.push_back(selector);
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof v);
    out.insert(out.end(), bytes, bytes + sizeof v);
  }
};

// The base the reader starts from: the paper's scene (assets/scenes/paper.yaml) as a planner of
// `drive` sees it, but for its 8-s episode, which is longer than kMaxTicks.
inline PlannerContext base_context(Drive drive) {
  PlannerContext c;
  c.dt = 0.1;
  c.ticks = 30;
  c.robot.drive = drive;
  c.wind.center = Vec2(3.0, 3.0);
  c.map.world_size = Vec2(6.0, 6.0);
  c.map.obstacles = {Rect{Vec2(1.5, 2.0), Vec2(0.6, 0.6)}, Rect{Vec2(4.0, 2.0), Vec2(0.6, 0.6)},
                     Rect{Vec2(2.0, 4.0), Vec2(0.6, 0.6)}, Rect{Vec2(4.0, 4.5), Vec2(0.6, 0.6)}};
  c.phi_told = -1.0;
  c.phi_true = -1.0;
  return c;
}

// One input, decoded.
struct Case {
  std::uint8_t planner = 0;  // index into the registry, modulo its size
  Drive drive = Drive::kHolonomic;
  std::vector<std::pair<std::uint8_t, double>> overrides;  // (planner_parameters() index modulo its size, value)
  PlannerContext context;
  struct Input {
    // 0: the tick after the last one; else `tick`. Bit 0x40 also says the sensor gave nothing
    // (PlannerInput::observed false), which leaves the ticks of older kept inputs as they were.
    std::uint8_t tick_mode = 0;
    int tick = 0;
    Vec4 observation = Vec4::Zero();
    Eigen::Matrix<double, 9, 1> robot = Eigen::Matrix<double, 9, 1>::Zero();  // the first 8 for a holonomic base
    Vec4 truth = Vec4::Zero();
  };
  std::vector<Input> inputs;
};

template <class IO>
void visit_vec(IO& io, Vec2& v) {
  io.real(v.x());
  io.real(v.y());
}

// Every field of the context, in the format's order.
template <class IO>
void visit_context(IO& io, PlannerContext& c) {
  io.real(c.dt);
  io.integer(c.ticks);
  RobotParams& r = c.robot;
  io.choice(r.drive, 2);
  visit_vec(io, r.base);
  visit_vec(io, r.joints);
  io.real(r.base_radius);
  visit_vec(io, r.links);
  io.real(r.max_base_accel);
  io.real(r.max_joint_accel);
  io.real(r.gripper);
  io.real(r.heading);
  io.real(r.max_turn_accel);
  WindField& w = c.wind;
  visit_vec(io, w.center);
  io.real(w.w_circular);
  io.real(w.w_central);
  io.real(w.w_obstacles);
  io.real(w.friction);
  io.choice(w.friction_law, 2);
  io.real(w.softening);
  BalloonMap& m = c.map;
  visit_vec(io, m.world_size);
  int n = static_cast<int>(m.obstacles.size());
  io.count(n, kMaxObstacles);
  m.obstacles.resize(static_cast<std::size_t>(n), Rect{Vec2(1.0, 1.0), Vec2(0.4, 0.4)});
  for (Rect& o : m.obstacles) {
    visit_vec(io, o.center);
    visit_vec(io, o.size);
  }
  io.real(m.balloon_radius);
  io.real(m.restitution);
  io.flag(m.collide_obstacles);
  io.flag(m.collide_walls);
  io.real(c.observation_noise);
  io.choice(c.measures, 2);
  io.real(c.phi_told);
  io.real(c.phi_noise);
  io.real(c.turbulence);
  io.real(c.catch_radius);
  io.u64(c.seed);
  io.real(c.phi_true);
}

// The whole input. Reading, the inputs' base values follow the last input (the balloon and the
// robot where they were), so that a few changed bytes make an episode of realistic inputs.
template <class IO>
void visit_case(IO& io, Case& k) {
  io.byte(k.planner);
  io.choice(k.drive, 2);
  int n = static_cast<int>(k.overrides.size());
  io.count(n, kMaxOverrides);
  k.overrides.resize(static_cast<std::size_t>(n), {0, 0.0});
  for (auto& [index, value] : k.overrides) {
    io.byte(index);
    io.real(value);
  }
  visit_context(io, k.context);
  int inputs = static_cast<int>(k.inputs.size()) - 1;
  io.count(inputs, kMaxInputs - 1);
  k.inputs.resize(static_cast<std::size_t>(inputs + 1));
  for (std::size_t i = 0; i < k.inputs.size(); ++i) {
    Case::Input& in = k.inputs[i];
    io.byte(in.tick_mode);
    io.integer(in.tick);
    for (int j = 0; j < 4; ++j) io.real(in.observation[j]);
    for (int j = 0; j < 9; ++j) io.real(in.robot[j]);
    for (int j = 0; j < 4; ++j) io.real(in.truth[j]);
    // Reading, the next input's base.
    if constexpr (IO::kReading) {
      if (i + 1 < k.inputs.size()) k.inputs[i + 1] = in;
    }
  }
}

// The input decoded onto the paper's scene. The inputs' robot states start at rest at the robot's start.
inline Case read_case(const std::uint8_t* data, std::size_t size) {
  Case k;
  ByteReader io(data, size);
  io.byte(k.planner);
  io.choice(k.drive, 2);
  // The base context depends on the drive, so the rest is read onto it.
  Case rest;
  rest.context = base_context(k.drive);
  rest.inputs.resize(1);
  rest.inputs[0].observation = Vec4(4.6, 1.2, -0.4, 0.7);
  rest.inputs[0].truth = Vec4(4.6, 1.2, -0.4, 0.7);
  const RobotParams& r = rest.context.robot;
  rest.inputs[0].robot.setZero();
  rest.inputs[0].robot.head<2>() = r.base;
  if (k.drive == Drive::kDifferential) {
    rest.inputs[0].robot[dx::kHeading] = r.heading;
    rest.inputs[0].robot.segment<2>(dx::kTheta1) = r.joints;
  } else {
    rest.inputs[0].robot.segment<2>(rx::kTheta1) = r.joints;
  }
  ByteReader again(data, size);
  rest.planner = k.planner;
  rest.drive = k.drive;
  visit_case(again, rest);
  // A valid tick count is reduced to keep the run short; an invalid one is kept, to be refused.
  int& t = rest.context.ticks;
  if (t >= 1 && t <= 1000000) t = (t - 1) % kMaxTicks + 1;
  return rest;
}

inline std::vector<std::uint8_t> write_case(Case k) {
  ByteWriter io;
  visit_case(io, k);
  return io.out;
}

// What replaying an input did.
struct Outcome {
  std::string planner;
  Drive drive = Drive::kHolonomic;
  bool refused = false;      // make or reset threw PlannerContextError
  std::string refusal;       // its what()
  int plans = 0;             // plan calls that returned
  std::string failure;       // empty unless the property failed: what failed
};

namespace detail {

inline std::string vec_text(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::ostringstream s;
  s.precision(17);
  s << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  s << "]";
  return s.str();
}

template <class Robot>
Outcome replay_with(const Case& k) {
  Outcome out;
  out.drive = Robot::kDrive;
  const PlannerRegistry<Robot>& registry = builtin_planners<Robot>();
  const auto& entry = registry.entries()[k.planner % registry.entries().size()];
  out.planner = entry.name;
  PlannerSettings settings;  // the release's, made cheaper (base_settings)
  settings.predictor.num_particles = 16;
  settings.reacher.end_iterations = 5;
  const auto& params = planner_parameters();
  for (const auto& [index, value] : k.overrides) {
    const PlannerParameter& p = params[index % params.size()];
    double v = value;
    if (!std::isfinite(v)) continue;
    double hi = p.max;
    if (p.integer) hi = std::min(hi, std::string(p.name) == "predictor.particles" ? kMaxParticles : kMaxCount);
    v = std::clamp(v, p.min, hi);
    if (p.integer) v = std::floor(v);
    p.set(settings, v);
  }
  PlannerContext context = k.context;
  // The oracle's rollout: the robot's own balloon model under the true phi (as the planner tests'
  // stand-in loop; the engine's BalloonOnlyWorld would cost a Box2D world per input). It may be
  // asked for no more ticks than the episode has.
  std::string rollout_failure;
  const PlannerContext& c = context;
  context.rollout = [&c, &rollout_failure](const Vec4& z0, int ticks, std::vector<Vec2>* path) {
    if (ticks > c.ticks && rollout_failure.empty()) {
      rollout_failure = "the rollout was asked for " + std::to_string(ticks) + " ticks of an episode of " +
                        std::to_string(c.ticks);
    }
    const BalloonModel model(c.wind, c.map, c.dt);
    Vec4 z = z0;
    if (path) {
      path->clear();
      path->push_back(z.head<2>());
    }
    for (int i = 0; i < std::min(ticks, c.ticks); ++i) {
      z = model.step(z, c.phi_true);
      if (path) path->push_back(z.head<2>());
    }
    return z;
  };
  std::unique_ptr<Planner<Robot>> planner;
  try {
    planner = entry.make(settings);
    planner->reset(context);
  } catch (const PlannerContextError& e) {
    out.refused = true;
    out.refusal = e.what();
    if (out.refusal.empty() || out.refusal.find('\n') != std::string::npos) {
      out.failure = "the refusal is not one line: '" + out.refusal + "'";
    }
    return out;
  } catch (const std::exception& e) {
    out.failure = std::string("make or reset threw another exception than PlannerContextError: ") + e.what();
    return out;
  }
  const Robot robot(context.robot, context.dt);
  const typename Robot::Control limit = robot.control_limit();
  int last_tick = -1;
  for (const Case::Input& in : k.inputs) {
    PlannerInput<Robot> input;
    input.tick = in.tick_mode == 0 ? (last_tick == std::numeric_limits<int>::max() ? last_tick : last_tick + 1) : in.tick;
    last_tick = input.tick;
    input.observation = in.observation;
    input.observed = (in.tick_mode & 0x40) == 0;
    input.robot = in.robot.template head<Robot::kStates>();
    if (planner->needs_truth()) input.truth = in.truth;
    std::string where = "plan " + std::to_string(out.plans) + " (tick " + std::to_string(input.tick) + ")";
    try {
      const PlanResult<Robot>& r = planner->plan(input);
      const typename Robot::Control& u = r.command;
      if (!u.allFinite() || (u.cwiseAbs().array() > limit.array()).any()) {
        out.failure = where + ": the command " + vec_text(u) + " is not finite within the limits " + vec_text(limit);
        return out;
      }
    } catch (const std::exception& e) {
      out.failure = where + " threw: " + e.what();
      return out;
    }
    if (!rollout_failure.empty()) {
      out.failure = where + ": " + rollout_failure;
      return out;
    }
    ++out.plans;
  }
  return out;
}

}  // namespace detail

inline Outcome replay(const Case& k) {
  if (k.drive == Drive::kDifferential) return detail::replay_with<DifferentialArm>(k);
  return detail::replay_with<HolonomicArm>(k);
}

inline Outcome replay(const std::uint8_t* data, std::size_t size) { return replay(read_case(data, size)); }

}  // namespace bc::fuzz
