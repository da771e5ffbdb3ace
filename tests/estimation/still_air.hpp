#pragma once
// A wind field with every term off (no circular, central or dispersion field, no friction): the
// balloon flies straight, so the tests can work outcomes by hand.
#include "planning/model/wind_field.hpp"

namespace bc::test {

inline WindField still_air() {
  WindField f;
  f.w_circular = 0.0;
  f.w_central = 0.0;
  f.w_obstacles = 0.0;
  f.friction = 0.0;
  return f;
}

}  // namespace bc::test
