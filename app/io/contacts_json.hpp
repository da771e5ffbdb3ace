#pragma once
// The contacts that began in an episode (or a tick) as a JSON object of six counts, the same in the
// episode log (docs/recording-format.md) and the eval JSON (docs/eval-format.md): the keys are
// engine/contact_pair.hpp's table, in its order. Header-only for the reason app/io/json_reader.hpp
// gives.
#include <array>
#include <limits>

#include <nlohmann/json.hpp>

#include "app/io/json_reader.hpp"
#include "engine/world.hpp"

namespace bc {

// The keys alone, in kContactPairs' order, for JsonReader::keys.
inline constexpr std::array<const char*, kContactPairs.size()> contact_count_names() {
  std::array<const char*, kContactPairs.size()> names{};
  for (std::size_t i = 0; i < names.size(); ++i) names[i] = kContactPairs[i].name;
  return names;
}

inline nlohmann::ordered_json contacts_json(const ContactCounts& c) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const ContactPairName& p : kContactPairs) j[p.name] = c[p.pair];
  return j;
}

// Reads the six counts (whole numbers in [0, INT_MAX]) of the object `in`, in the table's order.
// Whether other keys are refused is the format's rule: the caller checks with `in.keys` first.
template <class Json>
ContactCounts read_contact_counts(const JsonReader<Json>& in) {
  constexpr long long kMax = std::numeric_limits<int>::max();
  ContactCounts c;
  for (const ContactPairName& p : kContactPairs) c[p.pair] = static_cast<int>(in.at(p.name).integer(0, kMax));
  return c;
}

}  // namespace bc
