#include "engine/line_of_sight.hpp"

#include <algorithm>
#include <utility>

namespace bc {

bool segment_crosses_rect(const Vec2& a, const Vec2& b, const Rect& r) {
  // Liang-Barsky clipping against the open rectangle: the points a + s (b - a), s in [0, 1], strictly
  // inside both slabs lo < p < hi form an interval (s0, s1); the segment crosses r when it is not
  // empty. A graze leaves s0 == s1 (a corner) or an axis with no inside at all (an edge).
  double s0 = 0.0, s1 = 1.0;
  for (int i = 0; i < 2; ++i) {
    const double lo = r.center[i] - 0.5 * r.size[i];
    const double hi = r.center[i] + 0.5 * r.size[i];
    const double d = b[i] - a[i];
    if (d == 0.0) {
      if (!(a[i] > lo && a[i] < hi)) return false;
      continue;
    }
    double enter = (lo - a[i]) / d, leave = (hi - a[i]) / d;
    if (enter > leave) std::swap(enter, leave);
    s0 = std::max(s0, enter);
    s1 = std::min(s1, leave);
    if (!(s0 < s1)) return false;
  }
  return true;
}

bool sight_blocked(const Vec2& a, const Vec2& b, const std::vector<Rect>& obstacles) {
  return std::any_of(obstacles.begin(), obstacles.end(),
                     [&](const Rect& r) { return segment_crosses_rect(a, b, r); });
}

}  // namespace bc
