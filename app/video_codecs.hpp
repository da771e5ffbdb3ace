#pragma once
// The names of the video codecs (app/video.hpp), without OpenCV, for the command's notes.
#include <string>

namespace bc {

// A human name for a fourcc: "H.264 (avc1)", "MPEG-4 part 2 (mp4v)".
inline std::string codec_description(const std::string& fourcc) {
  if (fourcc == "avc1") return "H.264 (avc1)";
  if (fourcc == "mp4v") return "MPEG-4 part 2 (mp4v)";
  return fourcc;
}

}  // namespace bc
