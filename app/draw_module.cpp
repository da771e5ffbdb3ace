// The entry point of the drawing module balloon-draw.so (app/draw_api.hpp), its only exported symbol.
#include "app/draw_api.hpp"
#include "app/draw_fingerprint.hpp"

extern "C" __attribute__((visibility("default"))) const bc::DrawApi* bc_draw_module(std::size_t fingerprint) {
  return fingerprint == bc::draw_api_fingerprint() ? &bc::draw_library() : nullptr;
}
