// The MP4 of an episode: N ticks at dt 0.1 s give N * 3 + 1 frames at 30 frames/s (3 sub-frames per
// tick plus the final state), which reopen with the frame size written; wrong frames are refused.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/videoio.hpp>

#include "app/frame_outputs.hpp"
#include "app/video.hpp"
#include "app_test_util.hpp"

namespace bc {
namespace {

// Frames counted by decoding them all (CAP_PROP_FRAME_COUNT is an estimate from the duration).
int decoded_frames(const std::string& path, cv::Size* size) {
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  if (!cap.isOpened()) return -1;
  int n = 0;
  cv::Mat f;
  while (cap.read(f)) {
    if (n == 0 && size) *size = f.size();
    ++n;
  }
  return n;
}

// `ffprobe` of the first video stream: "codec,width,height,frames", or empty without ffprobe.
std::string ffprobe(const std::string& path) {
  if (std::system("command -v ffprobe >/dev/null 2>&1") != 0) return "";
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                          "stream=codec_name,width,height,nb_read_frames -of csv=p=0 '" + path + "'";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return "";
  char buf[256] = {0};
  std::string out;
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

TEST(Video, AnEpisodeOfNTicksReopensWithNTimesThreePlusOneFramesOfItsSize) {
  test::ScratchDir dir;
  const Scene scene = paper_scene();  // dt 0.1 s
  const int N = 6;
  RenderOptions o;
  o.video = dir / "run.mp4";
  o.width = 320;
  o.height = 240;
  std::string codec;
  {
    FrameOutputs out(scene, o);
    for (int t = 0; t <= N; ++t) {
      TickRecord r = test::synthetic_record(scene, t);
      r.balloon.x() += 0.05 * t;
      out.push(r);
    }
    out.finish();
    // Until commit() only the temporary file exists.
    EXPECT_FALSE(std::filesystem::exists(o.video));
    out.commit();
    codec = out.codec();
    EXPECT_DOUBLE_EQ(out.fps(), 30.0);
  }
  ASSERT_TRUE(codec == "avc1" || codec == "mp4v") << codec;
  EXPECT_EQ(dir.files(), std::vector<std::string>{"run.mp4"});
  cv::Size size;
  EXPECT_EQ(decoded_frames(o.video, &size), N * 3 + 1);
  EXPECT_EQ(size, cv::Size(320, 240));
  {
    cv::VideoCapture cap(o.video, cv::CAP_FFMPEG);
    EXPECT_NEAR(cap.get(cv::CAP_PROP_FPS), 30.0, 1e-6);
  }
  const std::string probe = ffprobe(o.video);
  if (!probe.empty()) {
    const std::string name = codec == "avc1" ? "h264" : "mpeg4";
    EXPECT_EQ(probe, name + ",320,240," + std::to_string(N * 3 + 1));
  }
}

TEST(Video, RefusesAFrameOfTheWrongSizeOrType) {
  test::ScratchDir dir;
  VideoOut v;
  ASSERT_TRUE(v.open(dir / "x.mp4", 30.0, cv::Size(64, 64)));
  EXPECT_THROW(v.write(cv::Mat(32, 64, CV_8UC3, cv::Scalar::all(0))), std::invalid_argument);
  EXPECT_THROW(v.write(cv::Mat(64, 64, CV_8UC1, cv::Scalar::all(0))), std::invalid_argument);
  v.write(cv::Mat(64, 64, CV_8UC3, cv::Scalar::all(0)));
  v.release();
  EXPECT_EQ(v.frames(), 1);
  EXPECT_EQ(decoded_frames(dir / "x.mp4", nullptr), 1);
}

}  // namespace
}  // namespace bc
