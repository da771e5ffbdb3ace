#include "engine/world_stats.hpp"

#include <stdexcept>

#include "engine/world.hpp"

namespace bc {

ContactShares free_balloon_contact_shares(const Scene& scene, int episodes, std::uint64_t first_seed) {
  if (episodes < 1) throw std::invalid_argument("free_balloon_contact_shares: episodes must be at least 1");
  ContactShares s;
  long ticks = 0;
  for (int e = 0; e < episodes; ++e) {
    World world(scene, first_seed + static_cast<std::uint64_t>(e));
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

}  // namespace bc
