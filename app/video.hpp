#pragma once
// MP4 output through OpenCV's FFmpeg backend: H.264 (`avc1`, plays in browsers) where this OpenCV
// build encodes it, else MPEG-4 part 2 (`mp4v`), chosen when the file is opened and reported.
// cv::VideoWriter drops frames of the wrong size or type without a word, so write() checks both.
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "app/video_codecs.hpp"

namespace bc {

struct VideoSettings {
  // Codecs to try in order: "avc1" (H.264), "mp4v" (MPEG-4 part 2). `--codec auto` is both.
  std::vector<std::string> codecs = {"avc1", "mp4v"};
};

class VideoOut {
 public:
  VideoOut() = default;
  ~VideoOut();
  VideoOut(const VideoOut&) = delete;
  VideoOut& operator=(const VideoOut&) = delete;

  // Opens `path` (its extension picks the container: .mp4) for 8-bit BGR frames of `size` at `fps`.
  // Returns false if no codec of the list opens.
  bool open(const std::string& path, double fps, cv::Size size, const VideoSettings& settings = {});
  bool is_open() const { return writer_.isOpened(); }
  // The fourcc chosen by open(), e.g. "avc1"; empty if not open.
  const std::string& codec() const { return codec_; }

  // Encodes one frame; throws std::invalid_argument if it is not CV_8UC3 of the opened size.
  void write(const cv::Mat& frame);
  // Finalises the file (writes the MP4 index): a video is playable only after this.
  void release();

  int frames() const { return frames_; }
  double encode_seconds() const { return encode_seconds_; }

 private:
  cv::VideoWriter writer_;
  cv::Size size_;
  std::string codec_;
  int frames_ = 0;
  double encode_seconds_ = 0.0;
};

}  // namespace bc
