// Planners on ticks without an observation (PlannerInput::observed false, a sensor that lost the
// balloon): naive holds its last observation and, before any, the end effector where it is; the
// filters predict without updating, exactly as when a non-finite observation is refused, but
// without counting a fault; ekf-pf still predicts a goal from that belief; the oracle does not look.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "planners/stand_in_loop.hpp"
#include "planning/planners/registry.hpp"

namespace bc {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

PlannerInput<HolonomicArm> input(int tick, const Vec4& o, bool observed, const Vec8& x) {
  PlannerInput<HolonomicArm> in;
  in.tick = tick;
  in.observation = o;
  in.observed = observed;
  in.robot = x;
  return in;
}

TEST(Unobserved, NaiveHoldsItsLastObservationAndCountsNoFault) {
  const PlannerContext c = stand_in::paper_context(Drive::kHolonomic, 3);
  std::unique_ptr<Planner<HolonomicArm>> naive = make_planner<HolonomicArm>("naive");
  naive->reset(c);
  const HolonomicArm robot(c.robot, c.dt);
  Vec8 x = robot.start_state();
  const PlanResult<HolonomicArm>* r = &naive->plan(input(0, Vec4(3.0, 2.5, 0.1, 0.0), true, x));
  EXPECT_EQ(r->belief.goal, Vec2(3.0, 2.5));
  // Unobserved ticks, one of them carrying a finite number the planner must not use.
  for (int t = 1; t <= 6; ++t) {
    x = robot.step(x, r->command);
    const Vec4 o = t == 3 ? Vec4(5.0, 5.0, 0.0, 0.0) : Vec4::Constant(kNan);
    r = &naive->plan(input(t, o, false, x));
    EXPECT_EQ(r->belief.goal, Vec2(3.0, 2.5)) << "tick " << t;
    EXPECT_FALSE(r->belief.observation_rejected) << "a missing observation is no fault";
    EXPECT_TRUE(r->command.allFinite());
  }
  // The next observation is the goal again.
  r = &naive->plan(input(7, Vec4(4.0, 2.0, 0.0, 0.0), true, robot.step(x, r->command)));
  EXPECT_EQ(r->belief.goal, Vec2(4.0, 2.0));
}

TEST(Unobserved, NaiveBeforeItsFirstObservationHoldsTheEndEffectorWhereItIs) {
  const PlannerContext c = stand_in::paper_context(Drive::kHolonomic, 3);
  std::unique_ptr<Planner<HolonomicArm>> naive = make_planner<HolonomicArm>("naive");
  naive->reset(c);
  const HolonomicArm robot(c.robot, c.dt);
  const Vec8 x = robot.start_state();
  // The paper's start: base (0.5, 0.5), theta1 = 0.785398 rad absolute, theta2 = 2.8 rad relative,
  // links 0.5 m: the end effector at base + 0.5 (cos theta1, sin theta1) + 0.5 (cos, sin)(theta1 + theta2).
  const double t1 = 0.785398, t12 = 0.785398 + 2.8;
  const Vec2 ee(0.5 + 0.5 * std::cos(t1) + 0.5 * std::cos(t12), 0.5 + 0.5 * std::sin(t1) + 0.5 * std::sin(t12));
  const PlanResult<HolonomicArm>& r = naive->plan(input(0, Vec4::Constant(kNan), false, x));
  EXPECT_LE((r.belief.goal - ee).norm(), 1e-12) << r.belief.goal.transpose();
  EXPECT_FALSE(r.belief.observation_rejected);
  // From rest, with its goal where the end effector already is, the robot barely moves: every
  // command is within a tenth of its limit.
  const Vec4 limit = robot.control_limit();
  for (int i = 0; i < 4; ++i) EXPECT_LE(std::abs(r.command[i]), 0.1 * limit[i]) << "command " << i;
}

// An unobserved tick is the prediction alone: the belief equals that of a planner handed a NaN
// observation it refuses (which leaves the prediction as it is), bit for bit, but it is no fault.
TEST(Unobserved, TheFiltersPredictWithoutUpdatingAndCountNoFault) {
  for (const char* name : {"ekf", "ekf-pf"}) {
    SCOPED_TRACE(name);
    const PlannerContext c = stand_in::paper_context(Drive::kHolonomic, 5);
    std::unique_ptr<Planner<HolonomicArm>> lost = make_planner<HolonomicArm>(name);
    std::unique_ptr<Planner<HolonomicArm>> refused = make_planner<HolonomicArm>(name);
    lost->reset(c);
    refused->reset(c);
    const HolonomicArm robot(c.robot, c.dt);
    const BalloonModel truth(c.wind, c.map, c.dt);
    Vec8 x = robot.start_state();
    Vec4 z(4.6, 1.2, -0.4, 0.7);
    Rng noise(5, Stream::kObservation);
    for (int t = 0; t < 30; ++t) {
      const double sigma = c.observation_noise * (robot.base(x) - z.head<2>()).norm();
      Vec4 o;
      for (int i = 0; i < 4; ++i) o[i] = z[i] + sigma * noise.normal();
      // Observed at ticks 0-4 and 15-19, lost in between and after.
      const bool observed = t < 5 || (t >= 15 && t < 20);
      const PlanResult<HolonomicArm>& a = lost->plan(input(t, observed ? o : Vec4::Constant(kNan), observed, x));
      const PlanResult<HolonomicArm>& b = refused->plan(input(t, observed ? o : Vec4::Constant(kNan), true, x));
      ASSERT_TRUE(a.belief.has_estimate);
      EXPECT_EQ(a.belief.estimate, b.belief.estimate) << "tick " << t;
      EXPECT_EQ(a.belief.cov, b.belief.cov) << "tick " << t;
      EXPECT_EQ(b.belief.observation_rejected, !observed) << "tick " << t;
      EXPECT_FALSE(a.belief.observation_rejected) << "tick " << t;
      if (!observed) {
        EXPECT_EQ(a.belief.nis, 0.0);
      }
      EXPECT_TRUE(a.command.allFinite());
      if (std::string(name) == "ekf-pf") {
        // The predictor still predicts the goal at T from the filter's belief.
        EXPECT_FALSE(a.belief.particles.empty()) << "tick " << t;
        EXPECT_TRUE(a.belief.goal.allFinite());
        EXPECT_EQ(a.belief.goal, b.belief.goal);
      }
      x = robot.step(x, a.command);
      z = truth.step(z, c.phi_true);
    }
  }
}

TEST(Unobserved, TheOracleDoesNotLookAtTheSensor) {
  const PlannerContext c = stand_in::paper_context(Drive::kHolonomic, 9);
  std::unique_ptr<Planner<HolonomicArm>> seeing = make_planner<HolonomicArm>("oracle");
  std::unique_ptr<Planner<HolonomicArm>> blind = make_planner<HolonomicArm>("oracle");
  seeing->reset(c);
  blind->reset(c);
  const HolonomicArm robot(c.robot, c.dt);
  const BalloonModel truth(c.wind, c.map, c.dt);
  Vec8 x = robot.start_state();
  Vec4 z(4.6, 1.2, -0.4, 0.7);
  for (int t = 0; t < 20; ++t) {
    PlannerInput<HolonomicArm> a = input(t, z, true, x), b = input(t, Vec4::Constant(kNan), false, x);
    a.truth = z;
    b.truth = z;
    const Vec4 ua = seeing->plan(a).command;
    const Vec4 ub = blind->plan(b).command;
    ASSERT_EQ(ua, ub) << "tick " << t;
    x = robot.step(x, ua);
    z = truth.step(z, c.phi_true);
  }
}

}  // namespace
}  // namespace bc
