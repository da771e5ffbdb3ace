#include "app/render_settings.hpp"

#include <algorithm>
#include <cmath>

namespace bc {

int sub_frames(double dt, double fps_min) {
  if (!(dt > 0.0) || !std::isfinite(dt)) return 1;
  return std::max(1, static_cast<int>(std::ceil(fps_min * dt - 1e-9)));
}

double video_fps(double dt, double fps_min) { return sub_frames(dt, fps_min) / dt; }

}  // namespace bc
