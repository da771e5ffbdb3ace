// Numerical faults (docs/reliability.md): a NaN or Inf in an observation, a covariance that loses
// positive definiteness, an iLQR solve that fails. Each is injected, and each must be detected,
// counted in the tick records and the summary, and handled so that the episode goes on to T.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <vector>

#include "app/recorder.hpp"
#include "app/sim/episode.hpp"
#include "control/arm_solver.hpp"
#include "engine/scene.hpp"
#include "planning/estimation/ekf.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/planners/goal_reacher.hpp"
#include "planning/planners/registry.hpp"

namespace bc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The paper scene, shortened to 40 ticks: every fault below happens well inside it, and the tests
// stay quick under the sanitizers.
Scene scene40() {
  Scene s = paper_scene();
  s.duration = 4.0;
  return s;
}

struct FaultyRun {
  std::vector<TickRecord> records;
  EpisodeSummary summary;
};

FaultyRun run(const std::string& planner, const FaultInjection& faults, std::uint64_t seed = 3) {
  EpisodeOptions o;
  o.planner = planner;
  o.seed = seed;
  o.measure_time = false;
  o.faults = faults;
  FaultyRun r;
  r.summary = run_episode(scene40(), o, [&](const TickRecord& t) { r.records.push_back(t); });
  return r;
}

// The episode reached T with a finite state at every tick and controls within the limits.
void expect_completed(const FaultyRun& r) {
  const Scene scene = scene40();
  ASSERT_EQ(r.records.size(), static_cast<std::size_t>(scene.ticks()) + 1);
  EXPECT_EQ(r.summary.ticks, scene.ticks());
  EXPECT_TRUE(std::isfinite(r.summary.epsilon));
  const Eigen::Vector4d limit = robot_control_limit(scene.robot);
  for (const TickRecord& t : r.records) {
    EXPECT_TRUE(t.robot.allFinite()) << "tick " << t.tick;
    EXPECT_TRUE(t.control.allFinite()) << "tick " << t.tick;
    EXPECT_TRUE((t.control.cwiseAbs().array() <= limit.array() + 1e-12).all()) << "tick " << t.tick;
  }
}

// The summary's counts are the sums of the tick records' flags.
void expect_summary_counts_records(const FaultyRun& r) {
  FaultCounts sum;
  for (const TickRecord& t : r.records) {
    sum.observations_rejected += t.faults.observation_rejected ? 1 : 0;
    sum.covariance_repairs += t.faults.covariance_repairs;
    sum.solver_failures += t.faults.solver_failed ? 1 : 0;
    sum.solver_not_converged += (!t.faults.solver_converged && !t.faults.solver_failed) ? 1 : 0;
  }
  EXPECT_EQ(r.summary.faults.observations_rejected, sum.observations_rejected);
  EXPECT_EQ(r.summary.observations_rejected, sum.observations_rejected);
  EXPECT_EQ(r.summary.faults.covariance_repairs, sum.covariance_repairs);
  EXPECT_EQ(r.summary.faults.solver_failures, sum.solver_failures);
  EXPECT_EQ(r.summary.faults.solver_not_converged, sum.solver_not_converged);
}

TEST(NumericalFaults, NanAndInfObservationsAreRejectedCountedAndTheEpisodeGoesOn) {
  for (const std::string planner : {"naive", "ekf-pf"}) {
    SCOPED_TRACE(planner);
    const FaultyRun clean = run(planner, {});
    FaultInjection f;
    f.nan_observation_ticks = {5, 6, 7};
    f.inf_observation_ticks = {20, 30};
    const FaultyRun r = run(planner, f);
    expect_completed(r);
    expect_summary_counts_records(r);
    for (int t : {5, 6, 7, 20, 30}) {
      const TickRecord& rec = r.records[static_cast<std::size_t>(t)];
      EXPECT_FALSE(rec.observation.allFinite()) << "tick " << t << ": the fault was injected";
      EXPECT_TRUE(rec.faults.observation_rejected) << "tick " << t;
      if (rec.has_estimate) {
        EXPECT_TRUE(rec.estimate.allFinite()) << "tick " << t;
      }
    }
    // Before the first fault the runs are the same.
    EXPECT_EQ(r.records[4].control, clean.records[4].control);
    EXPECT_GE(r.summary.faults.observations_rejected, 5);
  }
}

TEST(NumericalFaults, AnIndefiniteCovarianceIsRepairedCountedAndEverySigmaStaysPositiveDefinite) {
  // ekf here; ekf-pf has the same filter and meets this fault in EveryFaultAtOnceInEveryPlannerStillReachesT.
  const FaultyRun clean = run("ekf", {});
  EXPECT_EQ(clean.summary.faults.covariance_repairs, 0) << "the clean run needs no repair";
  FaultInjection f;
  f.planner.indefinite_covariance_ticks = {10, 30, 31};
  const FaultyRun r = run("ekf", f);
  expect_completed(r);
  expect_summary_counts_records(r);
  for (int t : {10, 30, 31}) EXPECT_GE(r.records[static_cast<std::size_t>(t)].faults.covariance_repairs, 1) << t;
  EXPECT_GE(r.summary.faults.covariance_repairs, 3);
  for (const TickRecord& t : r.records) {
    ASSERT_TRUE(t.has_estimate);
    // Independent of the filter's LDLT test: the smallest eigenvalue of the logged Sigma.
    const double min_ev = Eigen::SelfAdjointEigenSolver<Mat4>(t.cov).eigenvalues().minCoeff();
    EXPECT_GT(min_ev, 0.0) << "tick " << t.tick;
    EXPECT_TRUE(t.estimate.allFinite()) << "tick " << t.tick;
  }
}

TEST(NumericalFaults, AFailedSolveKeepsThePreviousPlanAndIsCounted) {
  for (const std::string planner : {"naive", "oracle"}) {
    SCOPED_TRACE(planner);
    const FaultyRun clean = run(planner, {});
    EXPECT_EQ(clean.summary.faults.solver_failures, 0) << "the clean run has no failed solve";
    FaultInjection f;
    f.planner.nan_goal_ticks = {21, 22, 23};
    const FaultyRun r = run(planner, f);
    expect_completed(r);
    expect_summary_counts_records(r);
    EXPECT_EQ(r.summary.faults.solver_failures, 3);
    for (int t : {21, 22, 23}) EXPECT_TRUE(r.records[static_cast<std::size_t>(t)].faults.solver_failed) << t;
    // Ticks 21-23 follow the plan made at tick 20: the end effector at ticks 21..24 is where that
    // plan put it (the robot moves on the solver's own linear model).
    const TickRecord& planned = r.records[20];
    ASSERT_GE(planned.ee_path.size(), 4u);
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR((r.records[static_cast<std::size_t>(21 + k)].ee - planned.ee_path[static_cast<std::size_t>(k)]).norm(),
                  0.0, 1e-9)
          << "tick " << 21 + k;
    }
    EXPECT_EQ(r.records[20].control, clean.records[20].control);  // identical up to the fault
  }
}

TEST(NumericalFaults, EveryFaultAtOnceInEveryPlannerStillReachesT) {
  FaultInjection f;
  f.nan_observation_ticks = {0, 1, 25};
  f.inf_observation_ticks = {2, 26};
  f.planner.indefinite_covariance_ticks = {3, 27, 39};
  f.planner.nan_goal_ticks = {0, 4, 28, 39};
  for (const std::string& planner : planner_names()) {
    SCOPED_TRACE(planner);
    const FaultyRun r = run(planner, f);
    expect_completed(r);
    expect_summary_counts_records(r);
    EXPECT_EQ(r.summary.faults.solver_failures, 4);
  }
}

TEST(NumericalFaults, TheLogCarriesEachTicksFaultsAndTheSummarysCounts) {
  FaultInjection f;
  f.nan_observation_ticks = {5};
  f.planner.indefinite_covariance_ticks = {10};
  f.planner.nan_goal_ticks = {12, 13};
  const FaultyRun r = run("ekf-pf", f);
  RecordingHeader h;
  h.scene = scene40();
  h.planner = "ekf-pf";
  std::string text = header_line(h) + "\n";
  for (const TickRecord& t : r.records) text += tick_line(t, false) + "\n";
  text += summary_line(r.summary) + "\n";
  const Recording back = parse_log(text, "faults.jsonl");
  ASSERT_EQ(back.records.size(), r.records.size());
  for (std::size_t i = 0; i < r.records.size(); ++i) {
    EXPECT_EQ(back.records[i].faults.observation_rejected, r.records[i].faults.observation_rejected);
    EXPECT_EQ(back.records[i].faults.covariance_repairs, r.records[i].faults.covariance_repairs);
    EXPECT_EQ(back.records[i].faults.solver_failed, r.records[i].faults.solver_failed);
    EXPECT_EQ(back.records[i].faults.solver_converged, r.records[i].faults.solver_converged);
  }
  EXPECT_TRUE(back.records[5].faults.observation_rejected);
  EXPECT_GE(back.records[10].faults.covariance_repairs, 1);
  EXPECT_TRUE(back.records[13].faults.solver_failed);
  EXPECT_EQ(back.summary.faults.solver_failures, 2);
  EXPECT_EQ(back.summary.faults.observations_rejected, back.summary.observations_rejected);
  EXPECT_EQ(back.summary.faults.covariance_repairs, r.summary.faults.covariance_repairs);
}

TEST(NumericalFaults, ALogWithoutTheFaultKeysStillReads) {
  // Logs written before the keys existed: the reader takes their absence as no faults.
  const FaultyRun r = run("naive", {});
  RecordingHeader h;
  h.scene = scene40();
  std::string text = header_line(h) + "\n";
  auto strip = [](std::string line) {
    const std::size_t at = line.find(",\"faults\":{");
    const std::size_t end = line.find('}', at);
    return line.erase(at, end + 1 - at);
  };
  for (const TickRecord& t : r.records) text += strip(tick_line(t, false)) + "\n";
  text += strip(summary_line(r.summary)) + "\n";
  ASSERT_EQ(text.find("faults"), std::string::npos);
  const Recording back = parse_log(text, "old.jsonl");
  EXPECT_EQ(back.summary.faults.observations_rejected, r.summary.observations_rejected);
  EXPECT_EQ(back.summary.faults.solver_failures, 0);
}

TEST(NumericalFaults, TheLogReaderRefusesMalformedFaultObjects) {
  const FaultyRun r = run("naive", {});
  RecordingHeader h;
  h.scene = scene40();
  const std::string head = header_line(h) + "\n" + tick_line(r.records[0], false) + "\n";
  auto message = [&](const std::string& tick_text) {
    try {
      parse_log(head + tick_text + "\n" + summary_line(r.summary) + "\n", "bad.jsonl");
    } catch (const LogError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string line = tick_line(r.records[1], false);
  const std::string good = "\"covariance_repairs\":0";
  ASSERT_NE(line.find(good), std::string::npos);
  EXPECT_EQ(message(std::string(line).replace(line.find(good), good.size(), "\"covariance_repairs\":-1")),
            "bad.jsonl:3: faults.covariance_repairs: out of range: -1 (expected 0 to 2147483647)");
  EXPECT_EQ(message(std::string(line).replace(line.find(good), good.size(), "\"repairs\":0")),
            "bad.jsonl:3: faults.covariance_repairs: missing key");
}

// ---- the components' own handling ----------------------------------------------------------------

TEST(NumericalFaults, ANonFiniteCovarianceMakesTheFilterReinitialiseFromTheNextObservation) {
  const Scene scene = paper_scene();
  BalloonEkf ekf(BalloonModel(make_wind_field(scene), make_balloon_map(scene), scene.dt), EkfSettings{});
  ekf.reset(-1.0);
  const Vec2 base(0.5, 0.5);
  ekf.step(Vec4(3.0, 4.0, 0.1, 0.0), base);
  ekf.step(Vec4(3.01, 4.0, 0.1, 0.0), base);
  Mat4 P = ekf.Sigma();
  P(2, 3) = P(3, 2) = kNaN;
  ekf.filter4().set_covariance_unchecked(P);
  const Vec4 o(3.02, 4.0, 0.1, 0.0);
  ekf.step(o, base);  // the prediction finds P non-finite; the update starts afresh from o
  EXPECT_EQ(ekf.stats().reinits, 1);
  EXPECT_TRUE(ekf.initialized());
  EXPECT_EQ(ekf.z(), o);
  EXPECT_TRUE(ekf.Sigma().allFinite());
  EXPECT_EQ(Eigen::LLT<Mat4>(ekf.Sigma()).info(), Eigen::Success);
}

TEST(NumericalFaults, ThePredictionRepairsAnIndefiniteCovarianceAndCountsIt) {
  const Scene scene = paper_scene();
  BalloonEkf ekf(BalloonModel(make_wind_field(scene), make_balloon_map(scene), scene.dt), EkfSettings{});
  ekf.reset(-1.0);
  ekf.step(Vec4(3.0, 4.0, 0.1, 0.0), Vec2(0.5, 0.5));
  // Position variances 1, correlation 2: eigenvalues -1 and 3 in the position block.
  Mat4 P = Mat4::Identity();
  P(0, 1) = P(1, 0) = 2.0;
  ekf.filter4().set_covariance_unchecked(P);
  ekf.predict();
  EXPECT_EQ(ekf.stats().kalman.repairs, 1);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat4>(ekf.Sigma()).eigenvalues().minCoeff(), 0.0);
}

TEST(NumericalFaults, TheSolverReportsANonFiniteGoalAsFailedAndARejectedHorizonThrows) {
  const Scene scene = paper_scene();
  const BalloonMap map = make_balloon_map(scene);
  test::ArmSolver solver(scene.robot, map.obstacles, map.world_size, IlqrSettings{}, 20);
  const Vec8 x0 = robot_start_state(scene.robot);
  for (const Vec2& goal : {Vec2(kNaN, 1.0), Vec2(1.0, kInf)}) {
    const IlqrResult& r = solver.solve(x0, goal, 20, {});
    EXPECT_TRUE(r.failed);
    EXPECT_EQ(r.status, IlqrStatus::kFailed);
    const IlqrResult& m = solver.solve_multistart(x0, goal, 20, {});
    EXPECT_TRUE(m.failed);
  }
  // A horizon beyond the buffers is refused before anything is touched, and the solver still works.
  EXPECT_THROW(solver.solve(x0, Vec2(2.0, 2.0), 20 * 1000, {}), std::invalid_argument);
  EXPECT_THROW(solver.solve(x0, Vec2(2.0, 2.0), 0, {}), std::invalid_argument);
  const IlqrResult& ok = solver.solve(x0, Vec2(2.0, 2.0), 20, {});
  EXPECT_FALSE(ok.failed);
  EXPECT_TRUE(std::isfinite(ok.cost));
}

TEST(NumericalFaults, AFailedFirstSolveBrakesTheRobotAtItsLimits) {
  const Scene scene = paper_scene();
  BalloonOnlyWorld oracle(scene);
  World world(scene, 1);
  GoalReacher<HolonomicArm> reacher;
  reacher.reset(make_planner_context(scene, world, oracle));
  Vec8 x = robot_start_state(scene.robot);
  // Moving: 1 m/s and -0.05 m/s on the base, 3 rad/s and 0 on the joints.
  x.tail<4>() << 1.0, -0.05, 3.0, 0.0;
  Belief debug;
  const Vec4 u = reacher.act(0, x, Vec2(kNaN, kNaN), debug);
  EXPECT_TRUE(debug.solver_failed);
  EXPECT_EQ(reacher.failures(), 1);
  // Hand-worked: -v/dt = (-10, 0.5, -30, 0), clamped to |a| <= 2 m/s^2 and |alpha| <= 6 rad/s^2.
  EXPECT_NEAR(u[0], -2.0, 1e-12);
  EXPECT_NEAR(u[1], 0.5, 1e-12);
  EXPECT_NEAR(u[2], -6.0, 1e-12);
  EXPECT_NEAR(u[3], 0.0, 1e-12);
  // A tick far beyond T asks for a horizon of one tick, not a negative one.
  const Vec4 late = reacher.act(scene.ticks() + 1000, x, Vec2(2.0, 2.0), debug);
  EXPECT_TRUE(late.allFinite());
}

}  // namespace
}  // namespace bc
