#include "app/frame_writer.hpp"

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace bc {
namespace fs = std::filesystem;

FrameWriter::FrameWriter(const Scene& scene, const RenderOptions& options)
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
    const double fps = video_fps(scene.dt, renderer_.settings().frames_per_second_min);
    if (!video_.open(video_file_->temp_path(), fps, renderer_.size(), vs)) {
      video_file_->discard();
      discard();
      throw std::runtime_error(options_.video + ": cannot open a video writer (codec " + options_.codec + ")");
    }
    codec_ = video_.codec();
  }
}

FrameWriter::~FrameWriter() {
  video_.release();
  // PendingFile removes an uncommitted video itself.
}

bool FrameWriter::wants_png(int tick, int sub, bool final) const {
  if (options_.png_dir.empty() || sub != 0) return false;
  return final || (options_.png_every > 0 && tick % options_.png_every == 0);
}

void FrameWriter::on_frame(const cv::Mat& frame, int tick, int sub, bool final) {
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

void FrameWriter::finish() {
  if (finished_) return;
  finished_ = true;
  stream_.finish();
  video_.release();
}

void FrameWriter::commit() {
  finish();
  if (video_file_) video_file_->commit();
}

void FrameWriter::discard() {
  video_.release();
  if (video_file_) video_file_->discard();
  std::error_code ec;
  for (const std::string& p : png_written_) fs::remove(p, ec);
  png_written_.clear();
  if (created_png_dir_) fs::remove(options_.png_dir, ec);  // only if empty
}

std::string FrameWriter::speed_line() const {
  char buf[256];
  const double draw = stream_.draw_seconds(), enc = video_.encode_seconds();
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
