#pragma once
// The six pairs of bodies whose contacts the world tells apart, as one enum with one table of their
// names: the scene's `contacts` keys (docs/scene-format.md), the counts the world keeps, and the
// keys of the episode log and the eval JSON all come from it.
#include <array>
#include <cstddef>

namespace bc {

enum class ContactPair { kBaseObstacle, kBaseWall, kBaseBalloon, kLinkBalloon, kBalloonObstacle, kBalloonWall };

struct ContactPairName {
  ContactPair pair;
  const char* name;
};

// Every pair, in the order the scene format, the log and the eval JSON list them.
inline constexpr std::array<ContactPairName, 6> kContactPairs{{
    {ContactPair::kBaseObstacle, "base_obstacle"},
    {ContactPair::kBaseWall, "base_wall"},
    {ContactPair::kBaseBalloon, "base_balloon"},
    {ContactPair::kLinkBalloon, "link_balloon"},
    {ContactPair::kBalloonObstacle, "balloon_obstacle"},
    {ContactPair::kBalloonWall, "balloon_wall"},
}};

constexpr const char* contact_pair_name(ContactPair p) { return kContactPairs[static_cast<std::size_t>(p)].name; }

// The member of a per-pair record (ContactCounts, ContactMatrix: one member per pair, named as the
// table names it) that holds pair p.
template <class PerPair>
constexpr auto& contact_pair_member(PerPair& r, ContactPair p) {
  switch (p) {
    case ContactPair::kBaseObstacle: return r.base_obstacle;
    case ContactPair::kBaseWall: return r.base_wall;
    case ContactPair::kBaseBalloon: return r.base_balloon;
    case ContactPair::kLinkBalloon: return r.link_balloon;
    case ContactPair::kBalloonObstacle: return r.balloon_obstacle;
    case ContactPair::kBalloonWall: break;
  }
  return r.balloon_wall;
}

}  // namespace bc
