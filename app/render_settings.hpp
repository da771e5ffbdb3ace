#pragma once
// What a frame shows and how it is laid out, without OpenCV: the overlays, the frame size, the
// sub-frame scheme of app/renderer.hpp and one frame's input. The `balloon` command, which links no
// OpenCV (app/draw_api.hpp), hands these to the drawing module.
#include <optional>
#include <string>

#include "app/sim/tick_record.hpp"

namespace bc {

// Each overlay can be switched off (`--no-ring` etc.; `play` toggles them with keys 1 to 6).
struct Overlays {
  bool ring = true;       // the observation (black ring) and its 1-sigma noise scale around the balloon
  bool estimate = true;   // the EKF estimate (blue dot) and its 1-sigma position ellipse
  bool goal = true;       // the predicted goal (green dot)
  bool particles = true;  // the predictor's particles (faint points)
  bool plan = true;       // the planned end-effector path (polyline)
  bool hud = true;        // text panel and legend
};

// A HUD strip at least this tall (px) shows FrameInput::hud_note on a line of its own; a shorter one
// appends the note to the second line.
constexpr int kHudNoteHeight = 100;

struct RenderSettings {
  int width = 800;            // px
  int height = 800;           // px
  int hud_height = 80;        // px, the strip at the top kept for the HUD (kept even with the HUD off,
                              // so that the camera does not depend on the overlays)
  double frames_per_second_min = 30.0;  // real-time playback rate the sub-frames must reach
  Overlays overlays;
};

// Sub-frames per tick: ceil(fps_min * dt), at least 1; a 1e-9 slack keeps 30 * 0.1 at 3.
int sub_frames(double dt, double fps_min = 30.0);
// The video's frame rate S / dt, frames per second.
double video_fps(double dt, double fps_min = 30.0);

// What one frame shows: record `a` (state t) moved towards `b` (state t+1) by alpha in [0, 1).
// With b null or alpha 0, exactly `a` (the final frame, and the PNG snapshots).
struct FrameInput {
  const TickRecord* a = nullptr;
  const TickRecord* b = nullptr;
  double alpha = 0.0;
  std::optional<int> caught_at;  // the first tick whose record is caught (drives the flash)
  std::string hud_note;          // an extra HUD line (play's score); empty for run and replay
};

}  // namespace bc
