// The planners behind one interface: the registry, and the oracle as the upper bound of the family.
#include <gtest/gtest.h>

#include <stdexcept>

#include "app/sim/episode.hpp"
#include "engine/scene.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/planners/goal_reacher.hpp"
#include "planning/planners/planner.hpp"
#include "planning/planners/registry.hpp"

namespace bc {
namespace {

TEST(PlannerRegistry, KnowsTheFourPlannersInEvaluationOrder) {
  const std::vector<std::string> expected = {"naive", "ekf", "ekf-pf", "oracle"};
  EXPECT_EQ(planner_names(), expected);
  for (const std::string& n : expected) EXPECT_EQ(make_planner(n)->name(), n);
}

TEST(PlannerRegistry, UnknownNameListsTheKnownOnes) {
  try {
    make_planner("ekf_pf");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("ekf_pf"), std::string::npos);
    EXPECT_NE(what.find("naive, ekf, ekf-pf, oracle"), std::string::npos);
  }
}

TEST(OraclePlanner, CatchesTheBalloonWithinOneCentimetreOnThePaperScene) {
  Scene scene = paper_scene();
  scene.balloon.start = Vec4(1.2, 3.6, 0.1, -0.1);  // free of obstacles, > 1 m from the base
  EpisodeOptions options;
  options.planner = "oracle";
  options.seed = 3;
  double max_control_excess = 0.0;
  const Eigen::Vector4d limit = robot_control_limit(scene.robot);
  const EpisodeSummary s = run_episode(scene, options, [&](const TickRecord& r) {
    max_control_excess = std::max(max_control_excess, (r.control.cwiseAbs() - limit).maxCoeff());
  });
  EXPECT_EQ(s.ticks, 80);
  EXPECT_LT(s.epsilon, 0.01);
  EXPECT_TRUE(s.success);
  EXPECT_LE(max_control_excess, 0.0);
  EXPECT_EQ(s.contacts.base_obstacle, 0);
  EXPECT_EQ(s.contacts.base_wall, 0);
}

TEST(GoalReacher, AllowsEndIterationsOnlyWhenFewTicksAreLeft) {
  const Scene scene = paper_scene();
  PlannerContext context;
  context.dt = scene.dt;
  context.ticks = 80;
  context.robot = scene.robot;
  context.map = make_balloon_map(scene);
  GoalReacherSettings settings;
  settings.ilqr.max_iterations = 1;
  settings.end_ticks = 10;
  settings.end_iterations = 25;
  settings.restart_every = 0;  // plain solves only
  settings.end_restart_every = 0;
  const Vec8 x = robot_start_state(scene.robot);
  // Within reach of the arm in 5 ticks, along the nonlinear FK: Gauss-Newton needs several steps.
  const Vec2 goal = end_effector(scene.robot, x) + Vec2(0.25, 0.3);
  // 80 ticks left: one iteration. 5 ticks left (a fresh reacher, so a cold start): more, up to 25.
  GoalReacher<HolonomicArm> early(settings);
  early.reset(context);
  Belief d_early;
  const Vec4 u = early.act(0, x, goal, d_early);
  EXPECT_EQ(d_early.solver_iterations, 1);
  // The planned path is FK_E of the plan's states 1..T: the first is where this tick's command
  // takes the end effector.
  ASSERT_EQ(d_early.ee_path.size(), 80u);
  EXPECT_EQ(d_early.ee_path.front(), end_effector(scene.robot, robot_step(x, u, scene.dt)));
  GoalReacher<HolonomicArm> late(settings);
  late.reset(context);
  Belief d_late;
  late.act(75, x, goal, d_late);
  EXPECT_GT(d_late.solver_iterations, 1);
  EXPECT_LE(d_late.solver_iterations, 25);
}

}  // namespace
}  // namespace bc

namespace bc {
namespace {

// p_catch: ekf-pf forecasts a probability every tick, the planners without a predictor none; on the
// paper scene's deterministic balloon, caught with a sharp last estimate, the last forecast is
// high. The commands are those of the same episode with the forecast's settings changed (it only
// observes).
TEST(CatchForecast, OnlyEkfPfGivesOneEveryTickInTheUnitInterval) {
  const Scene scene = paper_scene();
  for (const std::string& name : planner_names()) {
    EpisodeOptions options;
    options.planner = name;
    options.seed = 2;
    int with = 0, ticks = 0;
    double last = -1.0;
    run_episode(scene, options, [&](const TickRecord& r) {
      if (r.tick >= scene.ticks()) return;
      ++ticks;
      if (!r.p_catch) return;
      ++with;
      EXPECT_GE(*r.p_catch, 0.0) << name << " tick " << r.tick;
      EXPECT_LE(*r.p_catch, 1.0) << name << " tick " << r.tick;
      last = *r.p_catch;
    });
    EXPECT_EQ(with, name == "ekf-pf" ? ticks : 0) << name;
    if (name == "ekf-pf") {
      EXPECT_GT(last, 0.9);
    }
  }
}

TEST(CatchForecast, ItsSettingsDoNotChangeTheCommands) {
  const Scene scene = paper_scene();
  std::vector<Eigen::Vector4d> a, b;
  std::vector<double> pa, pb;
  EpisodeOptions options;
  options.planner = "ekf-pf";
  options.seed = 4;
  run_episode(scene, options, [&](const TickRecord& r) {
    a.push_back(r.control);
    pa.push_back(r.p_catch.value_or(-1.0));
  });
  options.planner_settings = planner_settings({{"catch.follow_time", 3.0}, {"catch.miss_scale", 2.0}});
  run_episode(scene, options, [&](const TickRecord& r) {
    b.push_back(r.control);
    pb.push_back(r.p_catch.value_or(-1.0));
  });
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "tick " << i;
  EXPECT_NE(pa, pb);
}

}  // namespace
}  // namespace bc
