#pragma once
// The contacts that began in an episode (or a tick) as a JSON object of six counts, the same in the
// episode log (docs/recording-format.md) and the eval JSON (docs/eval-format.md): one table of the
// keys, in the order both write them. Header-only for the reason app/json_reader.hpp gives.
#include <array>
#include <limits>

#include <nlohmann/json.hpp>

#include "app/json_reader.hpp"
#include "engine/world.hpp"

namespace bc {

struct ContactCountKey {
  const char* name;
  int ContactCounts::*count;
};

inline constexpr std::array<ContactCountKey, 6> kContactCountKeys{{
    {"base_obstacle", &ContactCounts::base_obstacle},
    {"base_wall", &ContactCounts::base_wall},
    {"base_balloon", &ContactCounts::base_balloon},
    {"link_balloon", &ContactCounts::link_balloon},
    {"balloon_obstacle", &ContactCounts::balloon_obstacle},
    {"balloon_wall", &ContactCounts::balloon_wall},
}};

// The keys alone, for JsonReader::keys.
inline constexpr std::array<const char*, kContactCountKeys.size()> contact_count_names() {
  std::array<const char*, kContactCountKeys.size()> names{};
  for (std::size_t i = 0; i < names.size(); ++i) names[i] = kContactCountKeys[i].name;
  return names;
}

inline nlohmann::ordered_json contacts_json(const ContactCounts& c) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const ContactCountKey& k : kContactCountKeys) j[k.name] = c.*k.count;
  return j;
}

// Reads the six counts (whole numbers in [0, INT_MAX]) of the object `in`, in the table's order.
// Whether other keys are refused is the format's rule: the caller checks with `in.keys` first.
template <class Json>
ContactCounts read_contact_counts(const JsonReader<Json>& in) {
  constexpr long long kMax = std::numeric_limits<int>::max();
  ContactCounts c;
  for (const ContactCountKey& k : kContactCountKeys) c.*k.count = static_cast<int>(in.at(k.name).integer(0, kMax));
  return c;
}

}  // namespace bc
