// Free balloons over whole random-start episodes: contacts with the obstacles and walls happen in a
// minority of them and the balloon keeps moving. Loose bounds on the world's calibration; the shares
// themselves are measured by bench/bench_world.cpp (BM_WorldContactShares; docs/engine.md quotes
// them against the reference prototype).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/scene.hpp"
#include "engine/world.hpp"

namespace bc {
namespace {

struct Shares {
  double obstacle = 0.0, wall = 0.0;  // shares of episodes with at least one contact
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
  }
  s.obstacle /= episodes;
  s.wall /= episodes;
  s.mean_speed /= static_cast<double>(ticks);
  return s;
}

TEST(WorldStatistics, ContactsHappenInAMinorityOfFreeEpisodesAndTheBalloonKeepsMoving) {
  constexpr int kEpisodes = 200;
  Scene paper = paper_scene();
  Scene gusty = paper_scene();
  gusty.name = "gusty";
  gusty.wind.turbulence = 0.8;
  for (const Scene* scene : {&paper, &gusty}) {
    const Shares s = contact_shares(*scene, kEpisodes);
    // Loose: contacts do not dominate, and the balloon keeps moving.
    EXPECT_LT(s.obstacle, 0.9) << scene->name;
    EXPECT_LT(s.wall, 0.9) << scene->name;
    EXPECT_GT(s.mean_speed, 0.3) << scene->name;
    EXPECT_LT(s.mean_speed, 3.0) << scene->name;
  }
}

}  // namespace
}  // namespace bc
