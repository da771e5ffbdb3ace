#pragma once
// The scene schema: which keys a scene file has, their units, ranges and defaults, and the checks
// across keys (the geometry, whole ticks), filling bc::Scene. docs/scene-format.md is its
// description for users. Private to bc_engine.
#include <cstddef>
#include <string>

#include "engine/scene.hpp"

namespace bc {

// The scene in `text`, read from `source` (which names it in messages and becomes Scene::source).
// Its own findings are SceneErrors; parse_scene turns anything else that escapes into one.
Scene scene_from_text(const std::string& text, const std::string& source);

// The words of a scene's enum keys: one table per key, for the schema and the writer alike.
template <typename E>
struct EnumName {
  const char* name;
  E value;
};

inline constexpr EnumName<FrictionLaw> kFrictionLawNames[] = {
    {"paper", FrictionLaw::kPaper},
    {"quadratic", FrictionLaw::kQuadratic},
};

inline constexpr EnumName<Drive> kDriveNames[] = {
    {"holonomic", Drive::kHolonomic},
    {"differential", Drive::kDifferential},
};

inline constexpr EnumName<Measurement> kMeasurementNames[] = {
    {"state", Measurement::kState},
    {"position", Measurement::kPosition},
};

// The word for `value` in `table` (the first word if it has none).
template <typename E, std::size_t N>
const char* name_of(const EnumName<E> (&table)[N], E value) {
  for (const EnumName<E>& n : table)
    if (n.value == value) return n.name;
  return table[0].name;
}

}  // namespace bc
