#pragma once
// Where the frames of an episode go: an MP4, PNG snapshots, and (for tests and `play`) a callback.
// Shared by run and replay (and later play), so that they render the same frame sequence the same
// way. Every file is written under a temporary name and renamed on commit() (app/sim/output_files.hpp).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/sim/output_files.hpp"
#include "app/renderer.hpp"
#include "app/video.hpp"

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
  std::function<void(const cv::Mat& frame, int tick, int sub, bool final)> on_frame;
};

// The PNG snapshot name of a tick: DIR/tick-0080.png.
std::string png_path(const std::string& dir, int tick);

class FrameOutputs {
 public:
  // Why these outputs cannot be written for an episode of `ticks` ticks (an existing file without
  // `force`, a missing or unwritable directory), or nothing. Call before the episode starts.
  static std::optional<std::string> check(const RenderOptions& options, int ticks, bool force);
  // The same for the frames and a log (`log` empty: none), as run and play write them: no file
  // named twice, then the log, then the frames.
  static std::optional<std::string> check(const RenderOptions& options, const std::string& log, int ticks, bool force);

  // Opens the video under its temporary name and creates the PNG directory. Throws
  // std::runtime_error if the video cannot be opened with any codec.
  FrameOutputs(const Scene& scene, const RenderOptions& options);
  ~FrameOutputs();
  FrameOutputs(const FrameOutputs&) = delete;  // the frame stream calls back into this object
  FrameOutputs& operator=(const FrameOutputs&) = delete;

  // Whether anything is drawn at all.
  bool active() const;
  // Records t = 0..k in order; the last one before finish() is shown as the final frame.
  void push(const TickRecord& r);
  // Draws the final frame and finalises the video (still under its temporary name).
  void finish();
  // Renames the outputs to their final names; throws std::runtime_error if that fails.
  void commit();
  // Removes whatever was written (and the PNG directory, if it was created and is left empty).
  void discard();

  const Renderer& renderer() const { return renderer_; }
  // For play: the overlays and the extra HUD line of the frames drawn from now on (its keys 1 to 6
  // and the manual-mode score change them mid-episode).
  void set_overlays(const Overlays& overlays) { renderer_.overlays() = overlays; }
  void set_hud_note(std::string note) { stream_.set_hud_note(std::move(note)); }
  int frames() const { return stream_.frames(); }
  int video_frames() const { return video_.frames(); }
  int pngs() const { return pngs_; }
  double fps() const { return fps_; }
  const std::string& codec() const { return codec_; }  // empty without a video
  double draw_seconds() const { return stream_.draw_seconds(); }
  double encode_seconds() const { return video_.encode_seconds(); }
  // "render: N frames WxH: drawing X frames/s; drawing + encoding (codec) Y frames/s".
  std::string speed_line() const;

 private:
  void on_frame(const cv::Mat& frame, int tick, int sub, bool final);
  bool wants_png(int tick, int sub, bool final) const;

  RenderOptions options_;
  Renderer renderer_;
  FrameStream stream_;
  std::unique_ptr<PendingFile> video_file_;
  VideoOut video_;
  std::string codec_;
  double fps_ = 0.0;
  bool created_png_dir_ = false;
  int pngs_ = 0;
  std::vector<std::string> png_written_;
  bool finished_ = false;
};

}  // namespace bc
