// How often a free balloon meets the obstacles and walls over whole episodes: a measurement of the
// world's calibration (docs/engine.md quotes it), with only loose sanity bounds asserted. The issue's
// reference prototype saw about 5 % (obstacle) and 0 % (wall) of episodes in the paper scene, 40 %
// and 45 % in the gusty one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/scene.hpp"
#include "engine/world.hpp"

namespace bc {
namespace {

struct Shares {
  double obstacle = 0.0, wall = 0.0, robot = 0.0;
  double mean_speed = 0.0;  // m/s, over all ticks of all episodes
};

Shares contact_shares(const Scene& scene, int episodes) {
  Shares s;
  long ticks = 0;
  for (int e = 0; e < episodes; ++e) {
    World world(scene, static_cast<std::uint64_t>(1000 + e));
    while (!world.done()) {
      world.step(Eigen::Vector4d::Zero());
      s.mean_speed += world.balloon().tail<2>().norm();
      ++ticks;
    }
    const ContactCounts& c = world.contacts();
    s.obstacle += c.balloon_obstacle > 0;
    s.wall += c.balloon_wall > 0;
    s.robot += (c.base_balloon + c.link_balloon) > 0;
  }
  s.obstacle /= episodes;
  s.wall /= episodes;
  s.robot /= episodes;
  s.mean_speed /= static_cast<double>(ticks);
  return s;
}

TEST(WorldStatistics, ShareOfRandomStartEpisodesWithBalloonContacts) {
  constexpr int kEpisodes = 200;
  Scene paper = paper_scene();
  Scene gusty = paper_scene();
  gusty.name = "gusty";
  gusty.wind.turbulence = 0.8;
  for (const Scene* scene : {&paper, &gusty}) {
    const Shares s = contact_shares(*scene, kEpisodes);
    std::printf("%s: %d random-start episodes, zero command: balloon touched an obstacle in %.1f %%, a wall in "
                "%.1f %%, the robot in %.1f %%; mean balloon speed %.2f m/s\n",
                scene->name.c_str(), kEpisodes, 100.0 * s.obstacle, 100.0 * s.wall, 100.0 * s.robot,
                s.mean_speed);
    // Loose: contacts happen but do not dominate, and the balloon keeps moving.
    EXPECT_LT(s.obstacle, 0.9);
    EXPECT_LT(s.wall, 0.9);
    EXPECT_GT(s.mean_speed, 0.3);
    EXPECT_LT(s.mean_speed, 3.0);
  }
}

}  // namespace
}  // namespace bc
