#pragma once
// Where the frames of an episode go: an MP4, PNG snapshots, and (for tests and `play`) a callback.
// Shared by run and replay (and play), so that they render the same frame sequence the same way.
// Every file is written under a temporary name and renamed on commit() (app/sim/output_files.hpp).
// The drawing itself is the drawing module's (app/draw_api.hpp, app/frame_writer.hpp), reached only
// when something is to be drawn: a run with none of these outputs never loads it.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/draw_api.hpp"
#include "app/render_settings.hpp"
#include "app/sim/output_files.hpp"
#include "app/video_codecs.hpp"

namespace bc {

struct RenderOptions {
  std::string video;      // MP4 path; empty: no video
  std::string png_dir;    // directory of PNG snapshots; empty: none
  int png_every = 0;      // ticks between snapshots (tick % K == 0); 0: only the final frame
  int width = 800;        // px
  int height = 800;       // px
  int hud_height = 80;    // px, the HUD strip at the top (play: kHudNoteHeight, for its score line)
  Overlays overlays;
  std::string codec = "auto";  // auto (avc1, else mp4v) | avc1 | mp4v
  // Sees every frame drawn (after the video and PNGs have it); null: frames are drawn only for the
  // video and the PNGs.
  // cv::Mat stays opaque here; a caller that looks at the pixels includes OpenCV itself.
  std::function<void(const cv::Mat& frame, int tick, int sub, bool final)> on_frame;
};

// The PNG snapshot name of a tick: DIR/tick-0080.png.
inline std::string png_path(const std::string& dir, int tick) {
  char name[32];
  std::snprintf(name, sizeof name, "tick-%04d.png", tick);
  return (std::filesystem::path(dir) / name).string();
}

class FrameOutputs {
 public:
  // Why these outputs cannot be written for an episode of `ticks` ticks (an existing file without
  // `force`, a missing or unwritable directory), or nothing. Call before the episode starts.
  static std::optional<std::string> check(const RenderOptions& options, int ticks, bool force);
  // The same for the frames and a log (`log` empty: none), as run and play write them: no file
  // named twice, then the log, then the frames.
  static std::optional<std::string> check(const RenderOptions& options, const std::string& log, int ticks, bool force);

  // When anything is to be drawn: opens the video under its temporary name and creates the PNG
  // directory. Throws std::runtime_error if the video cannot be opened with any codec, or the
  // drawing module cannot be loaded.
  FrameOutputs(const Scene& scene, const RenderOptions& options);
  ~FrameOutputs();
  FrameOutputs(const FrameOutputs&) = delete;
  FrameOutputs& operator=(const FrameOutputs&) = delete;

  // Whether anything is drawn at all.
  bool active() const { return sink_ != nullptr; }
  // Records t = 0..k in order; the last one before finish() is shown as the final frame.
  void push(const TickRecord& r);
  // Draws the final frame and finalises the video (still under its temporary name).
  void finish();
  // Renames the outputs to their final names; throws std::runtime_error if that fails.
  void commit();
  // Removes whatever was written (and the PNG directory, if it was created and is left empty).
  void discard();

  // For play: the overlays and the extra HUD line of the frames drawn from now on (its keys 1 to 6
  // and the manual-mode score change them mid-episode).
  void set_overlays(const Overlays& overlays);
  void set_hud_note(std::string note);
  int frames() const;
  int video_frames() const;
  int pngs() const;
  double fps() const { return fps_; }
  const std::string& codec() const;  // empty without a video
  // "render: N frames WxH: drawing X frames/s; drawing + encoding (codec) Y frames/s"; empty when
  // nothing was drawn.
  std::string speed_line() const;

 private:
  std::unique_ptr<FrameSink> sink_;  // null: nothing to draw
  double fps_ = 0.0;
};

}  // namespace bc
