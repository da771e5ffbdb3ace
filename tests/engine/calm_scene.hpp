#pragma once
#include "engine/scene.hpp"

namespace bc::test {

// A scene with no wind at all: a balloon at rest stays at rest.
inline Scene calm(Scene s) {
  s.wind.w_circular = 0.0;
  s.wind.w_central = 0.0;
  s.wind.w_obstacles = 0.0;
  s.wind.friction = 0.0;
  return s;
}

}  // namespace bc::test
