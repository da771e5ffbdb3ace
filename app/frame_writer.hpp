#pragma once
// The drawing half of FrameOutputs (app/frame_outputs.hpp), in the drawing module: the renderer, the
// frame stream, the video under its temporary name and the PNG snapshots of one episode.
#include <memory>
#include <string>
#include <vector>

#include "app/draw_api.hpp"
#include "app/frame_outputs.hpp"
#include "app/renderer.hpp"
#include "app/video.hpp"

namespace bc {

class FrameWriter final : public FrameSink {
 public:
  // Opens the video under its temporary name and creates the PNG directory. Throws
  // std::runtime_error if the video cannot be opened with any codec.
  FrameWriter(const Scene& scene, const RenderOptions& options);
  ~FrameWriter() override;
  FrameWriter(const FrameWriter&) = delete;  // the frame stream calls back into this object
  FrameWriter& operator=(const FrameWriter&) = delete;

  void push(const TickRecord& r) override { stream_.push(r); }
  void finish() override;
  void commit() override;
  void discard() override;
  void set_overlays(const Overlays& overlays) override { renderer_.overlays() = overlays; }
  void set_hud_note(std::string note) override { stream_.set_hud_note(std::move(note)); }
  int frames() const override { return stream_.frames(); }
  int video_frames() const override { return video_.frames(); }
  int pngs() const override { return pngs_; }
  const std::string& codec() const override { return codec_; }
  std::string speed_line() const override;

 private:
  void on_frame(const cv::Mat& frame, int tick, int sub, bool final);
  bool wants_png(int tick, int sub, bool final) const;

  RenderOptions options_;
  Renderer renderer_;
  FrameStream stream_;
  std::unique_ptr<PendingFile> video_file_;
  VideoOut video_;
  std::string codec_;
  bool created_png_dir_ = false;
  int pngs_ = 0;
  std::vector<std::string> png_written_;
  bool finished_ = false;
};

}  // namespace bc
