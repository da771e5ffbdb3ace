// Free balloons over whole random-start episodes: contacts with the obstacles and walls happen in a
// minority of them and the balloon keeps moving. Loose bounds on the world's calibration
// (engine/world_stats.hpp); the shares themselves are measured by bench/bench_world.cpp
// (BM_WorldContactShares; docs/engine.md quotes them against the reference prototype).
#include <gtest/gtest.h>

#include "engine/scene.hpp"
#include "engine/world_stats.hpp"

namespace bc {
namespace {

TEST(WorldStatistics, ContactsHappenInAMinorityOfFreeEpisodesAndTheBalloonKeepsMoving) {
  constexpr int kEpisodes = 200;
  Scene paper = paper_scene();
  Scene gusty = paper_scene();
  gusty.name = "gusty";
  gusty.wind.turbulence = 0.8;
  for (const Scene* scene : {&paper, &gusty}) {
    const ContactShares s = free_balloon_contact_shares(*scene, kEpisodes);
    // Loose: contacts do not dominate, and the balloon keeps moving.
    EXPECT_LT(s.obstacle, 0.9) << scene->name;
    EXPECT_LT(s.wall, 0.9) << scene->name;
    EXPECT_GT(s.mean_speed, 0.3) << scene->name;
    EXPECT_LT(s.mean_speed, 3.0) << scene->name;
  }
}

}  // namespace
}  // namespace bc
