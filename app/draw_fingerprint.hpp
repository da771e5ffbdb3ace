#pragma once
// The module and the command that loads it must agree on the layout of everything that crosses
// app/draw_api.hpp: a module left over from another build is refused rather than trusted. The sizes
// catch most changes of layout; kDrawApiVersion the rest.
#include <cstddef>

#include "app/draw_api.hpp"
#include "app/eval/result.hpp"
#include "app/frame_outputs.hpp"

namespace bc {

inline std::size_t draw_api_fingerprint() {
  std::size_t h = kDrawApiVersion;
  for (std::size_t size : {sizeof(Scene), sizeof(TickRecord), sizeof(RenderOptions), sizeof(RenderSettings),
                           sizeof(FrameInput), sizeof(eval::EvalResult), sizeof(DrawApi)}) {
    h = h * 1000003u + size;
  }
  return h;
}

}  // namespace bc
