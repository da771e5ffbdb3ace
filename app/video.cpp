#include "app/video.hpp"

#include <chrono>
#include <stdexcept>

namespace bc {

VideoOut::~VideoOut() { release(); }

bool VideoOut::open(const std::string& path, double fps, cv::Size size, const VideoSettings& settings) {
  release();
  frames_ = 0;
  encode_seconds_ = 0.0;
  for (const std::string& c : settings.codecs) {
    if (c.size() != 4) continue;
    const int fourcc = cv::VideoWriter::fourcc(c[0], c[1], c[2], c[3]);
    // CAP_FFMPEG explicitly: the default backend order tries GStreamer first, which fills stderr
    // with noise for a path it cannot open.
    if (writer_.open(path, cv::CAP_FFMPEG, fourcc, fps, size, true)) {
      size_ = size;
      codec_ = c;
      return true;
    }
  }
  codec_.clear();
  return false;
}

void VideoOut::write(const cv::Mat& frame) {
  if (!writer_.isOpened()) throw std::logic_error("VideoOut::write: not open");
  if (frame.type() != CV_8UC3 || frame.size() != size_) {
    throw std::invalid_argument("VideoOut::write: frame is " + std::to_string(frame.cols) + "x" +
                                std::to_string(frame.rows) + " of type " + std::to_string(frame.type()) +
                                ", the video " + std::to_string(size_.width) + "x" + std::to_string(size_.height) +
                                " CV_8UC3");
  }
  const auto t0 = std::chrono::steady_clock::now();
  writer_.write(frame);
  encode_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++frames_;
}

void VideoOut::release() {
  if (writer_.isOpened()) {
    const auto t0 = std::chrono::steady_clock::now();
    writer_.release();
    encode_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
}

}  // namespace bc
