// The episode loop with a sensor that loses the balloon: with every observation after tick 0 lost
// (dropout 1), every planner on either drive still gives finite commands within the limits for the
// whole episode, the records say why each observation is missing, and no fault is counted.
#include <gtest/gtest.h>

#include <cmath>

#include "app/sim/episode.hpp"
#include "engine/scene.hpp"

namespace bc {
namespace {

TEST(LostObservations, EverythingMissingAfterTickZeroStillGivesFiniteCommandsWithinTheLimits) {
  for (const Drive drive : {Drive::kHolonomic, Drive::kDifferential}) {
    Scene scene = paper_scene();
    scene.robot.drive = drive;
    scene.observation_dropout = 1.0;
    const RobotParams& rp = scene.robot;
    // The limits by hand: [base, base, joint, joint], the second a turning one for a differential base.
    const Eigen::Vector4d limit(rp.max_base_accel, drive == Drive::kDifferential ? rp.max_turn_accel : rp.max_base_accel,
                                rp.max_joint_accel, rp.max_joint_accel);
    for (const std::string& name : planner_names()) {
      SCOPED_TRACE(name + (drive == Drive::kDifferential ? ", differential" : ", holonomic"));
      EpisodeOptions o;
      o.planner = name;
      o.seed = 4;
      o.measure_time = false;
      int ticks = 0;
      const EpisodeSummary s = run_episode(scene, o, [&](const TickRecord& r) {
        if (r.tick == scene.ticks()) return;  // the final state: no command
        ++ticks;
        if (r.tick == 0) {
          EXPECT_EQ(r.observation_lost, ObservationLoss::kNone);
          EXPECT_TRUE(r.observation.allFinite());
        } else {
          EXPECT_EQ(r.observation_lost, ObservationLoss::kDropout) << "tick " << r.tick;
        }
        ASSERT_TRUE(r.control.allFinite()) << "tick " << r.tick;
        for (int i = 0; i < 4; ++i) ASSERT_LE(std::abs(r.control[i]), limit[i]) << "tick " << r.tick << " u" << i;
        EXPECT_FALSE(r.faults.observation_rejected) << "tick " << r.tick;
        if (name == "ekf" || name == "ekf-pf") {
          ASSERT_TRUE(r.has_estimate) << "tick " << r.tick;
          EXPECT_TRUE(r.estimate.allFinite() && r.cov.allFinite()) << "tick " << r.tick;
        }
        EXPECT_TRUE(r.goal.allFinite()) << "tick " << r.tick;
      });
      EXPECT_EQ(ticks, scene.ticks());
      EXPECT_EQ(s.observations_rejected, 0);
      EXPECT_EQ(s.faults.solver_failures, 0);
    }
  }
}

}  // namespace
}  // namespace bc
