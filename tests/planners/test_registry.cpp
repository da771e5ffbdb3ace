// A planner the library has never seen is added by one registry entry (registry.hpp): made by name,
// listed after the four shipped ones with its description, named in the unknown-name error; a name
// already taken is refused.
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/scene.hpp"
#include "planning/planners/registry.hpp"

namespace bc {
namespace {

// The smallest planner there is: a zero command every tick, on the context the shipped ones take.
class HoldPlanner final : public Planner<HolonomicArm> {
 public:
  std::string name() const override { return "hold"; }
  void reset(const PlannerContext& context) override {
    check_context(context, HolonomicArm::kDrive);
    resets_++;
  }
  const PlanResult<HolonomicArm>& plan(const PlannerInput<HolonomicArm>&) override {
    result_.belief.clear();
    result_.command.setZero();
    return result_;
  }
  int resets() const { return resets_; }

 private:
  PlanResult<HolonomicArm> result_;
  int resets_ = 0;
};

const char* const kHoldDescription = "holds the robot where it is: a zero command every tick";

PlannerRegistry<HolonomicArm> registry_with_hold() {
  PlannerRegistry<HolonomicArm> registry = builtin_planners<HolonomicArm>();
  registry.add({"hold", kHoldDescription,
                [](const PlannerSettings&) -> std::unique_ptr<Planner<HolonomicArm>> { return std::make_unique<HoldPlanner>(); }});
  return registry;
}

PlannerContext paper_context() {
  const Scene scene = paper_scene();
  PlannerContext c;
  c.dt = scene.dt;
  c.ticks = scene.ticks();
  c.robot = scene.robot;
  c.wind = make_wind_field(scene);
  c.map = make_balloon_map(scene);
  c.phi_told = -1.1;
  c.rollout = [](const Vec4& z, int, std::vector<Vec2>*) { return z; };
  return c;
}

TEST(PlannerRegistryExtension, OneEntryAddsAPlannerMadeByName) {
  const PlannerRegistry<HolonomicArm> registry = registry_with_hold();
  std::unique_ptr<Planner<HolonomicArm>> planner = registry.make("hold");
  ASSERT_NE(planner, nullptr);
  EXPECT_EQ(planner->name(), "hold");
  ASSERT_NE(dynamic_cast<HoldPlanner*>(planner.get()), nullptr);
  EXPECT_FALSE(planner->needs_truth());

  // It runs as any planner does: reset with a context, then a command per tick.
  planner->reset(paper_context());
  EXPECT_EQ(static_cast<HoldPlanner*>(planner.get())->resets(), 1);
  PlannerInput<HolonomicArm> in;
  in.observation = Vec4(3.0, 3.0, 0.1, -0.2);
  in.robot = robot_start_state(RobotParams{});
  in.robot.tail<4>() = Vec4(0.3, -0.1, 0.2, 0.0);
  const PlanResult<HolonomicArm>& r = planner->plan(in);
  EXPECT_EQ(r.command, Vec4::Zero());

  // The shipped planners are still made from the copy.
  for (const char* name : {"naive", "ekf", "ekf-pf", "oracle"}) EXPECT_EQ(registry.make(name)->name(), name);
}

TEST(PlannerRegistryExtension, TheNewPlannerIsListedAfterTheFourWithItsDescription) {
  const PlannerRegistry<HolonomicArm> registry = registry_with_hold();
  EXPECT_EQ(registry.names(), (std::vector<std::string>{"naive", "ekf", "ekf-pf", "oracle", "hold"}));
  ASSERT_EQ(registry.entries().size(), 5u);
  EXPECT_EQ(registry.entries()[4].name, "hold");
  EXPECT_EQ(registry.entries()[4].description, kHoldDescription);
  const PlannerEntry<HolonomicArm>* entry = registry.find("hold");
  ASSERT_NE(entry, nullptr);
  EXPECT_EQ(entry->description, kHoldDescription);
  // The shipped table is a copy's source, not changed by it.
  EXPECT_EQ(builtin_planners<HolonomicArm>().names(), (std::vector<std::string>{"naive", "ekf", "ekf-pf", "oracle"}));
  EXPECT_EQ(builtin_planners<HolonomicArm>().find("hold"), nullptr);
  EXPECT_EQ(planner_names(), (std::vector<std::string>{"naive", "ekf", "ekf-pf", "oracle"}));
}

TEST(PlannerRegistryExtension, AnUnknownNameListsAllFive) {
  const PlannerRegistry<HolonomicArm> registry = registry_with_hold();
  try {
    registry.make("hover");
    FAIL() << "an unknown name was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'hover'"), std::string::npos) << what;
    EXPECT_NE(what.find("naive, ekf, ekf-pf, oracle, hold"), std::string::npos) << what;
  }
}

TEST(PlannerRegistryExtension, ATakenNameIsRefused) {
  PlannerRegistry<HolonomicArm> registry = registry_with_hold();
  const auto make_hold = [](const PlannerSettings&) -> std::unique_ptr<Planner<HolonomicArm>> {
    return std::make_unique<HoldPlanner>();
  };
  for (const std::string taken : {"ekf", "hold"}) {
    try {
      registry.add({taken, "another", make_hold});
      FAIL() << "the taken name '" << taken << "' was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + taken + "'"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(registry.add({"", "no name", make_hold}), std::invalid_argument);
  EXPECT_THROW(registry.add({"no-factory", "no factory", nullptr}), std::invalid_argument);
  // Nothing was added by the refused entries, and the first "ekf" is still the shipped one.
  EXPECT_EQ(registry.names().size(), 5u);
  EXPECT_EQ(registry.find("ekf")->description, builtin_planners<HolonomicArm>().find("ekf")->description);
  EXPECT_EQ(registry.make("ekf")->name(), "ekf");
}

}  // namespace
}  // namespace bc
