// The planners' settings by name (`--set`): the table's defaults are the release's, every entry
// reaches the field it names, bad overrides are refused with the setting's name, and the settings
// reach the planners an episode builds.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "app/sim/episode.hpp"
#include "engine/scene.hpp"
#include "planning/planners/planner_settings.hpp"

namespace bc {
namespace {

// The release's values, as docs/commands.md lists them (written out here, not read from the code).
const std::map<std::string, double>& documented_defaults() {
  static const std::map<std::string, double> d = {
      {"solver.iterations", 5},         {"solver.line_search_steps", 10},  {"solver.restart_every", 5},
      {"solver.candidate_iterations", 5}, {"solver.detours", 2},         {"solver.detour_offset", 0.8},
      {"solver.end_ticks", 20},         {"solver.end_iterations", 30},     {"solver.end_restart_every", 1},
      {"solver.end_detours", 0},        {"cost.lambda_u", 1e-3},           {"cost.w_terminal", 100},
      {"cost.w_reach", 10},             {"cost.reach_max", 0.6},           {"cost.w_obstacle", 5000},
      {"cost.obstacle_clearance", 0.05}, {"cost.w_wall", 5000},            {"cost.wall_clearance", 0.05},
      {"cost.balloon_weight", 5000},    {"cost.balloon_clearance", 0.1},   {"cost.arm_clearance", 0.05},
      {"predictor.particles", 300},     {"predictor.reuse_ess", 0.1},      {"filter.q_pos", 1e-3},
      {"filter.q_vel", 1e-2},
      {"filter.kick_full_covariance", 1}, {"filter.second_order", 1},      {"filter.augment_phi", 0},
      {"filter.initial_velocity_std", 0.5}, {"catch.follow_time", 0.5},  {"catch.miss_scale", 1},
  };
  return d;
}

TEST(PlannerSettings, TheTableHoldsEverySettingOnceWithTheReleaseDefaults) {
  const PlannerSettings defaults = planner_settings({});
  std::set<std::string> names;
  for (const PlannerParameter& p : planner_parameters()) {
    EXPECT_TRUE(names.insert(p.name).second) << p.name << " twice";
    ASSERT_TRUE(documented_defaults().count(p.name)) << p.name << " is not documented";
    EXPECT_EQ(p.get(defaults), documented_defaults().at(p.name)) << p.name;
    EXPECT_LE(p.min, p.get(defaults)) << p.name;
    EXPECT_GE(p.max, p.get(defaults)) << p.name;
    EXPECT_EQ(find_planner_parameter(p.name), &p);
  }
  EXPECT_EQ(names.size(), documented_defaults().size());
  EXPECT_EQ(find_planner_parameter("solver.iteration"), nullptr);
}

TEST(PlannerSettings, EachOverrideSetsItsOwnFieldAndNoOther) {
  const PlannerSettings defaults;
  for (const PlannerParameter& p : planner_parameters()) {
    // A value inside the range that differs from the default: one up, or one down at the top, or
    // the middle of a range narrower than one.
    const double d = p.get(defaults);
    const double v = d + 1.0 <= p.max ? d + 1.0 : d - 1.0 >= p.min ? d - 1.0 : 0.5 * (p.min + p.max) + 0.125;
    const PlannerSettings s = planner_settings({{p.name, v}});
    EXPECT_EQ(p.get(s), v) << p.name;
    for (const PlannerParameter& q : planner_parameters()) {
      if (&q != &p) {
        EXPECT_EQ(q.get(s), q.get(defaults)) << "setting " << p.name << " moved " << q.name;
      }
    }
  }
  // The fields themselves, spot-checked by name.
  const PlannerSettings s = planner_settings({{"solver.iterations", 9}, {"predictor.particles", 40}, {"cost.w_reach", 2.5}});
  EXPECT_EQ(s.reacher.ilqr.max_iterations, 9);
  EXPECT_EQ(s.predictor.num_particles, 40);
  EXPECT_EQ(s.reacher.cost.w_reach, 2.5);
  const PlannerSettings f = planner_settings({{"filter.second_order", 0}, {"filter.augment_phi", 1}, {"filter.q_vel", 0.5}});
  EXPECT_FALSE(f.filter.second_order);
  EXPECT_TRUE(f.filter.augment_phi);
  EXPECT_EQ(f.filter.q_vel, 0.5);
}

TEST(PlannerSettings, RefusesUnknownRepeatedOutOfRangeAndFractionalValuesByName) {
  const auto message = [](const std::vector<SettingOverride>& o) {
    try {
      planner_settings(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message({{"solver.iteration", 7}}).find("unknown setting 'solver.iteration'"), std::string::npos);
  EXPECT_NE(message({{"solver.iterations", 7}, {"solver.iterations", 8}}).find("solver.iterations: given twice"),
            std::string::npos);
  EXPECT_NE(message({{"solver.iterations", 0}}).find("solver.iterations: 0 is out of range (expected a whole number in [1, 1000])"),
            std::string::npos);
  EXPECT_NE(message({{"solver.iterations", 2.5}}).find("not a whole number"), std::string::npos);
  EXPECT_NE(message({{"cost.lambda_u", 0.0}}).find("cost.lambda_u"), std::string::npos);
  EXPECT_NE(message({{"cost.w_reach", std::nan("")}}).find("out of range"), std::string::npos);
  EXPECT_NE(message({{"predictor.particles", 1e7}}).find("[1, 1000000]"), std::string::npos);
}

std::vector<TickRecord> episode(const std::string& planner, const std::vector<SettingOverride>& overrides) {
  EpisodeOptions o;
  o.planner = planner;
  o.seed = 7;
  o.measure_time = false;
  o.planner_settings = planner_settings(overrides);
  std::vector<TickRecord> records;
  run_episode(paper_scene(), o, [&](const TickRecord& r) { records.push_back(r); });
  return records;
}

TEST(PlannerSettings, TheDefaultsGivenExplicitlyGiveTheSameEpisodeBitForBit) {
  const std::vector<TickRecord> a = episode("ekf-pf", {});
  const std::vector<TickRecord> b = episode("ekf-pf", {{"solver.iterations", 5}, {"predictor.particles", 300},
                                                       {"cost.w_reach", 10}});
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].robot, b[i].robot) << "tick " << i;
    EXPECT_EQ(a[i].control, b[i].control) << "tick " << i;
  }
}

TEST(PlannerSettings, TheSettingsReachThePlannersOfAnEpisode) {
  // The particle count is visible in the records: one final position per particle.
  const std::vector<TickRecord> few = episode("ekf-pf", {{"predictor.particles", 40}});
  std::size_t with_particles = 0;
  for (const TickRecord& r : few) {
    if (r.particles.empty()) continue;
    ++with_particles;
    EXPECT_EQ(r.particles.size(), 40u) << "tick " << r.tick;
  }
  EXPECT_GT(with_particles, 70u);
  // A planner without a predictor ignores the particle count, bit for bit.
  const std::vector<TickRecord> a = episode("naive", {}), b = episode("naive", {{"predictor.particles", 40}});
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].control, b[i].control) << "tick " << i;
  // A filter setting reaches the filter: with phi estimated the estimate's record differs, and
  // naive, which has no filter, is unchanged by it.
  const std::vector<TickRecord> told = episode("ekf", {}), learnt = episode("ekf", {{"filter.augment_phi", 1}});
  ASSERT_EQ(told.size(), learnt.size());
  EXPECT_NE(told.back().estimate, learnt.back().estimate);
  const std::vector<TickRecord> c = episode("naive", {{"filter.augment_phi", 1}});
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].control, c[i].control) << "tick " << i;
  // A solver setting changes every planner's commands: a near-zero goal weight leaves the robot
  // with only its effort to minimise, so it stays at rest.
  const std::vector<TickRecord> idle = episode("naive", {{"cost.w_terminal", 0}, {"cost.w_reach", 0}});
  for (const TickRecord& r : idle) EXPECT_LT(r.control.norm(), 1e-9) << "tick " << r.tick;
  EXPECT_GT(a[10].control.norm(), 0.1);
}

}  // namespace
}  // namespace bc
