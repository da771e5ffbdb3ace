#include "app/frame_outputs.hpp"

#include <filesystem>
#include <stdexcept>

namespace bc {
namespace fs = std::filesystem;

std::optional<std::string> FrameOutputs::check(const RenderOptions& options, const std::string& log, int ticks,
                                                bool force) {
  if (auto p = same_output({options.video, log})) return p;
  if (!log.empty()) {
    if (auto p = output_problem(log, force)) return p;
  }
  return check(options, ticks, force);
}

std::optional<std::string> FrameOutputs::check(const RenderOptions& o, int ticks, bool force) {
  if (!o.video.empty()) {
    if (auto p = output_problem(o.video, force)) return p;
    if (fs::path(o.video).extension() != ".mp4") return o.video + ": the video must be an .mp4 file";
    if (o.width % 2 != 0 || o.height % 2 != 0) {
      return o.video + ": the frame size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
             " must be even for the video";
    }
  }
  if (!o.png_dir.empty()) {
    if (auto p = directory_problem(o.png_dir)) return p;
    std::error_code ec;
    if (fs::is_directory(o.png_dir, ec) && !force) {
      // The snapshots a full episode would write: every K-th tick and the final state T.
      for (int t = 0; t <= ticks; ++t) {
        const bool wanted = t == ticks || (o.png_every > 0 && t % o.png_every == 0);
        if (wanted && fs::exists(png_path(o.png_dir, t), ec)) {
          return png_path(o.png_dir, t) + ": exists (pass --force to overwrite)";
        }
      }
    }
  }
  return std::nullopt;
}

FrameOutputs::FrameOutputs(const Scene& scene, const RenderOptions& options)
    : fps_(video_fps(scene.dt, RenderSettings{}.frames_per_second_min)) {
  if (!options.video.empty() || !options.png_dir.empty() || options.on_frame) {
    sink_ = draw_api().frame_sink(scene, options);
  }
}

FrameOutputs::~FrameOutputs() = default;

void FrameOutputs::push(const TickRecord& r) {
  if (sink_) sink_->push(r);
}

void FrameOutputs::finish() {
  if (sink_) sink_->finish();
}

void FrameOutputs::commit() {
  if (sink_) sink_->commit();
}

void FrameOutputs::discard() {
  if (sink_) sink_->discard();
}

void FrameOutputs::set_overlays(const Overlays& overlays) {
  if (sink_) sink_->set_overlays(overlays);
}

void FrameOutputs::set_hud_note(std::string note) {
  if (sink_) sink_->set_hud_note(std::move(note));
}

int FrameOutputs::frames() const { return sink_ ? sink_->frames() : 0; }
int FrameOutputs::video_frames() const { return sink_ ? sink_->video_frames() : 0; }
int FrameOutputs::pngs() const { return sink_ ? sink_->pngs() : 0; }

const std::string& FrameOutputs::codec() const {
  static const std::string none;
  return sink_ ? sink_->codec() : none;
}

std::string FrameOutputs::speed_line() const { return sink_ ? sink_->speed_line() : std::string(); }

}  // namespace bc
