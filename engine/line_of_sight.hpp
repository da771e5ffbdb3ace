#pragma once
// The sensor's line of sight (the scene's observation.occlusion): the segment from the robot base's
// centre to the balloon's centre, blocked by any obstacle it passes through.
#include <vector>

#include "planning/model/types.hpp"

namespace bc {

// Whether the segment from a to b passes through the inside of the rectangle r. A segment that only
// touches r's border (runs along an edge, or meets a corner) does not: the sight grazes the
// obstacle's face. Exact in the inputs' arithmetic: no tolerance.
bool segment_crosses_rect(const Vec2& a, const Vec2& b, const Rect& r);

// Whether any of `obstacles` blocks the segment from a to b (segment_crosses_rect).
bool sight_blocked(const Vec2& a, const Vec2& b, const std::vector<Rect>& obstacles);

}  // namespace bc
