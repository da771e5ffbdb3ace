#include "app/frame_outputs.hpp"

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace bc {
namespace fs = std::filesystem;

std::string png_path(const std::string& dir, int tick) {
  char name[32];
  std::snprintf(name, sizeof name, "tick-%04d.png", tick);
  return (fs::path(dir) / name).string();
}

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
    : options_(options),
      renderer_(scene, [&] {
        RenderSettings s;
        s.width = options.width;
        s.height = options.height;
        s.hud_height = options.hud_height;
        s.overlays = options.overlays;
        return s;
      }()),
      stream_(renderer_, scene.dt, [this](const cv::Mat& f, int tick, int sub, bool final) { on_frame(f, tick, sub, final); }) {
  fps_ = video_fps(scene.dt, renderer_.settings().frames_per_second_min);
  if (!options_.video.empty() || options_.on_frame) {
    stream_.set_filter(nullptr);  // every frame
  } else {
    stream_.set_filter([this](int tick, int sub, bool final) { return wants_png(tick, sub, final); });
  }
  if (!options_.png_dir.empty()) {
    std::error_code ec;
    if (!fs::is_directory(options_.png_dir, ec)) {
      fs::create_directories(options_.png_dir, ec);
      if (ec) throw std::runtime_error(options_.png_dir + ": cannot create the directory: " + ec.message());
      created_png_dir_ = true;
    }
  }
  if (!options_.video.empty()) {
    remove_stale_partials(options_.video);
    video_file_ = std::make_unique<PendingFile>(options_.video);
    VideoSettings vs;
    if (options_.codec != "auto") vs.codecs = {options_.codec};
    if (!video_.open(video_file_->temp_path(), fps_, renderer_.size(), vs)) {
      video_file_->discard();
      discard();
      throw std::runtime_error(options_.video + ": cannot open a video writer (codec " + options_.codec + ")");
    }
    codec_ = video_.codec();
  }
}

FrameOutputs::~FrameOutputs() {
  video_.release();
  // PendingFile removes an uncommitted video itself.
}

bool FrameOutputs::active() const { return !options_.video.empty() || !options_.png_dir.empty() || options_.on_frame; }

bool FrameOutputs::wants_png(int tick, int sub, bool final) const {
  if (options_.png_dir.empty() || sub != 0) return false;
  return final || (options_.png_every > 0 && tick % options_.png_every == 0);
}

void FrameOutputs::on_frame(const cv::Mat& frame, int tick, int sub, bool final) {
  if (video_.is_open()) video_.write(frame);
  if (wants_png(tick, sub, final)) {
    const std::string path = png_path(options_.png_dir, tick);
    const bool ok = write_atomically(path, [&](const std::string& tmp) { return cv::imwrite(tmp, frame); });
    if (!ok) throw std::runtime_error(path + ": cannot write the PNG");
    png_written_.push_back(path);
    ++pngs_;
  }
  if (options_.on_frame) options_.on_frame(frame, tick, sub, final);
}

void FrameOutputs::push(const TickRecord& r) {
  if (active()) stream_.push(r);
}

void FrameOutputs::finish() {
  if (finished_) return;
  finished_ = true;
  if (active()) stream_.finish();
  video_.release();
}

void FrameOutputs::commit() {
  finish();
  if (video_file_) video_file_->commit();
}

void FrameOutputs::discard() {
  video_.release();
  if (video_file_) video_file_->discard();
  std::error_code ec;
  for (const std::string& p : png_written_) fs::remove(p, ec);
  png_written_.clear();
  if (created_png_dir_) fs::remove(options_.png_dir, ec);  // only if empty
}

std::string FrameOutputs::speed_line() const {
  char buf[256];
  const double draw = draw_seconds(), enc = encode_seconds();
  const int n = frames();
  const double draw_fps = draw > 0 ? n / draw : 0.0;
  if (video_.frames() > 0) {
    const double both = draw + enc > 0 ? n / (draw + enc) : 0.0;
    std::snprintf(buf, sizeof buf, "render: %d frames %dx%d: drawing %.0f frames/s; drawing + encoding %s %.0f frames/s",
                  n, renderer_.size().width, renderer_.size().height, draw_fps, codec_description(codec_).c_str(), both);
  } else {
    std::snprintf(buf, sizeof buf, "render: %d frames %dx%d: drawing %.0f frames/s", n, renderer_.size().width,
                  renderer_.size().height, draw_fps);
  }
  return buf;
}

}  // namespace bc
