// A planner refuses a context it cannot plan with, when it is reset (issue: "validate the planner's
// context once ... with an exception that names the field and what was expected"): every case of
// the issue, through make_planner and reset, for every planner and both drives. And whatever one
// tick's input holds, plan returns a finite command within the limits.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "planners/stand_in_loop.hpp"
#include "planning/planners/registry.hpp"

namespace bc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Drive other_drive(Drive d) { return d == Drive::kHolonomic ? Drive::kDifferential : Drive::kHolonomic; }

struct Case {
  std::string name;
  std::function<void(PlannerContext&)> spoil;
  std::string field;     // what() names it: "planner context: <field>"
  std::string expected;  // and says what was expected
};

std::vector<Case> cases(Drive drive) {
  // What a context holds when nobody set it.
  const PlannerContext defaults;
  const std::string own = drive == Drive::kHolonomic ? "holonomic" : "differential";
  const std::string wrong = drive == Drive::kHolonomic ? "differential" : "holonomic";
  return {
      {"dt = 0", [](PlannerContext& c) { c.dt = 0.0; }, "dt = 0", "expected a finite number > 0"},
      {"dt negative", [](PlannerContext& c) { c.dt = -0.1; }, "dt = -0.1", "expected a finite number > 0"},
      {"dt NaN", [](PlannerContext& c) { c.dt = kNaN; }, "dt = nan", "expected a finite number > 0"},
      {"ticks 0", [](PlannerContext& c) { c.ticks = 0; }, "ticks = 0", "expected a whole number of ticks in [1,"},
      {"ticks -5", [](PlannerContext& c) { c.ticks = -5; }, "ticks = -5", "expected a whole number of ticks in [1,"},
      {"phi_told NaN", [](PlannerContext& c) { c.phi_told = kNaN; }, "phi_told = nan", "expected the wind strength"},
      {"phi_told left unset", [defaults](PlannerContext& c) { c.phi_told = defaults.phi_told; }, "phi_told",
       "it has no default"},
      {"wind.center left unset", [defaults](PlannerContext& c) { c.wind.center = defaults.wind.center; },
       "wind.center[0]", "it has no default"},
      {"map.world_size left unset", [defaults](PlannerContext& c) { c.map.world_size = defaults.map.world_size; },
       "map.world_size[0]", "expected a finite number > 0"},
      {"an obstacle outside the world",
       [](PlannerContext& c) {
         c.map.obstacles[3].center = Vec2(4.0, 6.1);
       },
       "map.obstacles[3].center[1]", "expected the obstacle inside the world [0, 6]"},
      {"an obstacle across the world's edge",
       [](PlannerContext& c) {
         c.map.obstacles[0].center = Vec2(0.1, 2.0);
       },
       "map.obstacles[0].center[0]", "expected the obstacle inside the world [0, 6]"},
      {"an obstacle of negative size", [](PlannerContext& c) { c.map.obstacles[2].size = Vec2(-0.4, 0.4); },
       "map.obstacles[2].size[0]", "expected a finite number > 0"},
      {"the robot starting inside an obstacle", [](PlannerContext& c) { c.robot.base = Vec2(4.0, 2.05); },
       "robot.base = [4, 2.05]", "expected the base disc clear of map.obstacles[1]"},
      {"the robot's disc overlapping an obstacle", [](PlannerContext& c) { c.robot.base = Vec2(2.0, 1.6); },
       "robot.base = [2, 1.6]", "expected the base disc clear of map.obstacles[0]"},
      {"the robot's base outside the world", [](PlannerContext& c) { c.robot.base = Vec2(6.5, 3.0); },
       "robot.base[0] = 6.5", "expected the base disc inside the world"},
      {"the robot's disc across the wall", [](PlannerContext& c) { c.robot.base = Vec2(3.0, 0.1); },
       "robot.base[1] = 0.1", "expected the base disc inside the world, in [0.25, 5.75]"},
      {"a drive that is not the planner's robot model's",
       [drive](PlannerContext& c) { c.robot.drive = other_drive(drive); }, "robot.drive = " + wrong,
       "expected " + own + ", the planner's robot model"},
  };
}

template <class Robot>
void expect_every_case_refused() {
  const Drive drive = Robot::kDrive;
  for (const Case& k : cases(drive)) {
    for (const std::string& name : planner_names()) {
      SCOPED_TRACE(std::string(Robot::kName) + " " + name + ": " + k.name);
      PlannerContext c = stand_in::paper_context(drive, 3);
      k.spoil(c);
      std::unique_ptr<Planner<Robot>> planner = make_planner<Robot>(name);
      try {
        planner->reset(c);
        ADD_FAILURE() << "accepted";
      } catch (const PlannerContextError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("planner context: " + k.field), std::string::npos) << what;
        EXPECT_NE(what.find(k.expected), std::string::npos) << what;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "not a PlannerContextError: " << e.what();
      }
    }
  }
}

TEST(PlannerContextCheck, EveryCaseOfTheIssueIsRefusedNamingTheFieldHolonomic) {
  expect_every_case_refused<HolonomicArm>();
}

TEST(PlannerContextCheck, EveryCaseOfTheIssueIsRefusedNamingTheFieldDifferential) {
  expect_every_case_refused<DifferentialArm>();
}

TEST(PlannerContextCheck, TheDefaultsThatBelongToOneSceneAreUnset) {
  const PlannerContext c;
  EXPECT_TRUE(std::isnan(c.phi_told));
  EXPECT_TRUE(std::isnan(c.wind.center.x()) && std::isnan(c.wind.center.y()));
  EXPECT_TRUE(std::isnan(c.map.world_size.x()) && std::isnan(c.map.world_size.y()));
}

template <class Robot>
void expect_valid_context_passes() {
  for (const std::string& name : planner_names()) {
    SCOPED_TRACE(std::string(Robot::kName) + " " + name);
    std::unique_ptr<Planner<Robot>> planner = make_planner<Robot>(name);
    EXPECT_NO_THROW(planner->reset(stand_in::paper_context(Robot::kDrive, 3)));
  }
}

TEST(PlannerContextCheck, AValidContextPassesForEveryPlanner) {
  expect_valid_context_passes<HolonomicArm>();
  expect_valid_context_passes<DifferentialArm>();
}

// ---------------------------------------------------------------------------------------------
// Bad input on one tick: the command stays finite and within the limits.

struct BadInput {
  const char* name;
  std::function<void(Vec4& observation, Eigen::Ref<Eigen::VectorXd> robot, Vec4& truth)> spoil;
  bool robot_state;  // the robot's own state is spoiled: the planner must say what it did
};

std::vector<BadInput> bad_inputs() {
  return {
      {"observation NaN", [](Vec4& o, Eigen::Ref<Eigen::VectorXd>, Vec4&) { o[0] = kNaN; }, false},
      {"observation all NaN", [](Vec4& o, Eigen::Ref<Eigen::VectorXd>, Vec4&) { o.setConstant(kNaN); }, false},
      {"observation Inf", [](Vec4& o, Eigen::Ref<Eigen::VectorXd>, Vec4&) { o[1] = kInf; }, false},
      {"observation 1e300", [](Vec4& o, Eigen::Ref<Eigen::VectorXd>, Vec4&) { o.setConstant(1e300); }, false},
      {"observation velocity -1e300", [](Vec4& o, Eigen::Ref<Eigen::VectorXd>, Vec4&) { o[3] = -1e300; }, false},
      {"robot state NaN", [](Vec4&, Eigen::Ref<Eigen::VectorXd> x, Vec4&) { x.setConstant(kNaN); }, true},
      {"robot base NaN", [](Vec4&, Eigen::Ref<Eigen::VectorXd> x, Vec4&) { x[0] = kNaN; }, true},
      {"truth NaN (the oracle's input)", [](Vec4&, Eigen::Ref<Eigen::VectorXd>, Vec4& z) { z[0] = kNaN; }, false},
  };
}

template <class Robot>
void expect_finite_commands_within_limits() {
  using State = typename Robot::State;
  const PlannerContext context = stand_in::paper_context(Robot::kDrive, 5);
  const Robot robot(context.robot, context.dt);
  const typename Robot::Control limit = robot.control_limit();
  const BalloonModel truth(context.wind, context.map, context.dt);
  for (const BadInput& bad : bad_inputs()) {
    for (int bad_tick : {0, 3}) {
      for (const std::string& name : planner_names()) {
        SCOPED_TRACE(std::string(Robot::kName) + " " + name + ": " + bad.name + " at tick " + std::to_string(bad_tick));
        std::unique_ptr<Planner<Robot>> planner = make_planner<Robot>(name);
        planner->reset(context);
        State x = robot.start_state();
        Vec4 z(4.6, 1.2, -0.4, 0.7);
        Rng noise(9, Stream::kObservation);
        for (int t = 0; t < 8; ++t) {
          PlannerInput<Robot> in;
          in.tick = t;
          const double sigma = context.observation_noise * (robot.base(x) - z.head<2>()).norm();
          for (int i = 0; i < 4; ++i) in.observation[i] = z[i] + sigma * noise.normal();
          in.robot = x;
          Vec4 given_truth = z;
          if (t == bad_tick) {
            Eigen::VectorXd spoilt = in.robot;
            bad.spoil(in.observation, spoilt, given_truth);
            in.robot = spoilt;
          }
          in.truth = given_truth;
          const PlanResult<Robot>& r = planner->plan(in);
          ASSERT_TRUE(r.command.allFinite()) << "tick " << t << ": " << r.command.transpose();
          for (int i = 0; i < Robot::kControls; ++i) {
            EXPECT_LE(std::abs(r.command[i]), limit[i]) << "tick " << t << ", control " << i;
          }
          if (t == bad_tick && bad.robot_state) {
            // Its plan could not come from this state: it kept the last one or braked, and says so.
            EXPECT_TRUE(r.belief.solver_failed || r.belief.fallback) << "tick " << t;
          }
          if (t == 7) {
            // One bad tick leaves nothing behind: by tick 7 the plan is solved afresh again.
            EXPECT_FALSE(r.belief.solver_failed);
            EXPECT_FALSE(r.belief.fallback);
          }
          x = robot.step(x, r.command);
          z = truth.step(z, context.phi_true);
        }
      }
    }
  }
}

TEST(PlannerBadInput, OneBadTickStillGivesFiniteCommandsWithinTheLimitsHolonomic) {
  expect_finite_commands_within_limits<HolonomicArm>();
}

TEST(PlannerBadInput, OneBadTickStillGivesFiniteCommandsWithinTheLimitsDifferential) {
  expect_finite_commands_within_limits<DifferentialArm>();
}

}  // namespace
}  // namespace bc
