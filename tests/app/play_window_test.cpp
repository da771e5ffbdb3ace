// `balloon play --window` for real: the built `balloon` program under a virtual X display
// (xvfb-run), with a script that pauses, toggles an overlay, resumes and quits: it must open the
// window, show the frames at real time, take the keys and exit 0 with a complete log. And what the
// window shows, read back from the X server's own framebuffer (Xvfb -fbdir keeps the screen in an
// XWD file): the frame, pixel for pixel, with nothing around it, and the help overlay where it is drawn.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "app/highgui_window.hpp"
#include "app/keys.hpp"
#include "app/recorder.hpp"
#include "app_test_util.hpp"

namespace bc {
namespace {

namespace fs = std::filesystem;

// The `balloon` program of this build: tests/app_tests -> app/balloon.
fs::path balloon_program() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return self.parent_path().parent_path() / "app" / "balloon";
}

TEST(PlayWindow, StartsAndQuitsUnderXvfb) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "xvfb-run is not installed (apt-get install xvfb xauth): the window mode is not tested";
  }
  const fs::path balloon = balloon_program();
  ASSERT_TRUE(fs::exists(balloon)) << balloon << " not found: build the balloon target";
  test::ScratchDir dir;
  std::ofstream(dir / "w.keys") << "wait 3\nspace\n1\nwait 2\nspace\nwait 2\nq\n";
  const std::string cmd = "xvfb-run -a -s '-screen 0 1024x1024x24' '" + balloon.string() + "' play --scene '" +
                          std::string(BC_SOURCE_DIR) + "/assets/scenes/paper.yaml' --planner naive --window --keys '" +
                          (dir / "w.keys") + "' --log '" + (dir / "w.jsonl") + "' > '" + (dir / "out.txt") +
                          "' 2> '" + (dir / "err.txt") + "'";
  const int status = std::system(cmd.c_str());
  std::ifstream err(dir / "err.txt");
  const std::string err_text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  ASSERT_TRUE(WIFEXITED(status)) << cmd;
  ASSERT_EQ(WEXITSTATUS(status), 0) << err_text;
  const Recording rec = read_log(dir / "w.jsonl");
  EXPECT_EQ(rec.records.back().tick, 5);  // 3 + 2 ticks; the wait while paused advanced nothing
  ASSERT_EQ(rec.key_events.size(), 4u);
  EXPECT_EQ(rec.key_events[1].action, "ring off");
  EXPECT_EQ(rec.key_events[3].action, "quit");
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// An XWD screen dump as Xvfb -fbdir keeps it (X11 XWD format 7: a header of CARD32 fields in the
// writer's byte order, the colormap, then the ZPixmap) as 8-bit BGR. Only the 32-bit TrueColor layout
// with 8-bit channels (a 24-bit screen) is read; anything else is an empty Mat and a failure.
cv::Mat read_xwd(const std::string& path) {
  const std::string d = slurp(path);
  if (d.size() < 100) {
    ADD_FAILURE() << path << ": " << d.size() << " bytes, no XWD header";
    return {};
  }
  const auto card = [&](std::size_t at, bool msb) {
    const auto b = [&](std::size_t i) { return static_cast<std::uint32_t>(static_cast<unsigned char>(d[at + i])); };
    return msb ? b(0) << 24 | b(1) << 16 | b(2) << 8 | b(3) : b(3) << 24 | b(2) << 16 | b(1) << 8 | b(0);
  };
  const bool msb = card(4, true) == 7;  // file_version
  const auto field = [&](int i) { return card(static_cast<std::size_t>(4 * i), msb); };
  const std::uint32_t header_size = field(0), width = field(4), height = field(5), byte_order = field(7),
                      bits_per_pixel = field(11), bytes_per_line = field(12), red = field(14), green = field(15),
                      blue = field(16), ncolors = field(19);
  if (field(1) != 7 || bits_per_pixel != 32 || red != 0xff0000 || green != 0xff00 || blue != 0xff) {
    ADD_FAILURE() << path << ": XWD version " << field(1) << ", " << bits_per_pixel << " bits per pixel, masks " << red
                  << "/" << green << "/" << blue << " (expected version 7, 32 bits, 8-bit channels)";
    return {};
  }
  const std::size_t pixels = header_size + 12u * ncolors;  // an XWDColor is 12 bytes
  if (d.size() < pixels + static_cast<std::size_t>(bytes_per_line) * height) {
    ADD_FAILURE() << path << ": " << d.size() << " bytes, short of the " << width << "x" << height << " pixels";
    return {};
  }
  cv::Mat out(static_cast<int>(height), static_cast<int>(width), CV_8UC3);
  for (std::uint32_t y = 0; y < height; ++y) {
    for (std::uint32_t x = 0; x < width; ++x) {
      const std::uint32_t v = card(pixels + y * bytes_per_line + 4u * x, byte_order == 1);
      out.at<cv::Vec3b>(static_cast<int>(y), static_cast<int>(x)) =
          cv::Vec3b(static_cast<unsigned char>(v & 0xff), static_cast<unsigned char>(v >> 8 & 0xff),
                    static_cast<unsigned char>(v >> 16 & 0xff));
    }
  }
  return out;
}

// Where `part` lies in `screen` pixel for pixel along its first and last rows, or (-1, -1).
cv::Point find_exact(const cv::Mat& screen, const cv::Mat& part) {
  for (int y = 0; y + part.rows <= screen.rows; ++y) {
    for (int x = 0; x + part.cols <= screen.cols; ++x) {
      if (screen.at<cv::Vec3b>(y, x) != part.at<cv::Vec3b>(0, 0)) continue;
      const cv::Rect r(x, y, part.cols, part.rows);
      if (cv::countNonZero(cv::Mat(cv::Mat(screen(r).row(0) != part.row(0)).reshape(1))) == 0 &&
          cv::countNonZero(cv::Mat(cv::Mat(screen(r).row(part.rows - 1) != part.row(part.rows - 1)).reshape(1))) == 0) {
        return {x, y};
      }
    }
  }
  return {-1, -1};
}

// The pixels where two BGR images of one size differ, as a mask.
cv::Mat differing(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat ne = a != b, any;
  cv::Mat channels[3];
  cv::split(ne, channels);
  cv::bitwise_or(channels[0], channels[1], any);
  cv::bitwise_or(any, channels[2], any);
  return any;
}

TEST(PlayWindow, TheWindowShowsTheFramePixelForPixelAndTheHelpOnlyInItsBox) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "xvfb-run is not installed (apt-get install xvfb xauth): the window mode is not tested";
  }
  const fs::path balloon = balloon_program();
  ASSERT_TRUE(fs::exists(balloon)) << balloon << " not found: build the balloon target";
  test::ScratchDir dir;
  fs::create_directories(dir.path() / "fb");
  // Paused at tick 5: a snapshot (the frame the window shows while paused, drawn by the same code),
  // 4 s to look; then the help and another snapshot, 4 s to look; then quit.
  std::ofstream(dir / "w.keys") << "wait 5\nspace\nc\nwait 40\nh\nc\nwait 40\nq\n";
  // Each screenshot: once the snapshot's file is there (written under a temporary name, then renamed),
  // 1.5 s for the window to repaint, then a copy of the X server's framebuffer.
  std::ofstream(dir / "run.sh") << "D=\"$1\"\n"
                                   "\"$2\" play --scene \"$3\" --planner naive --window --keys \"$D/w.keys\" "
                                   "--log \"$D/w.jsonl\" > \"$D/out.txt\" 2> \"$D/err.txt\" &\n"
                                   "p=$!\n"
                                   "shot() { i=0; while [ ! -e \"$D/$1\" ] && [ $i -lt 300 ]; do sleep 0.1; i=$((i+1)); done;\n"
                                   "  sleep 1.5; cp \"$D/fb/Xvfb_screen0\" \"$D/$2\"; }\n"
                                   "shot snapshot-seed1-tick-0005.png plain.xwd\n"
                                   "shot snapshot-seed1-tick-0005-2.png help.xwd\n"
                                   "wait $p\n";
  // -br: a black root window, so that anything the window draws around the frame shows; -nocursor:
  // the pointer, which the server draws into its framebuffer, off.
  const std::string cmd = "xvfb-run -a -s '-screen 0 1024x1024x24 -br -nocursor -fbdir " + (dir / "fb") + "' sh '" +
                          (dir / "run.sh") + "' '" + dir.path().string() + "' '" + balloon.string() + "' '" +
                          std::string(BC_SOURCE_DIR) + "/assets/scenes/paper.yaml'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << cmd;
  ASSERT_EQ(WEXITSTATUS(status), 0) << slurp(dir / "err.txt");
  const Recording rec = read_log(dir / "w.jsonl");
  ASSERT_GE(rec.key_events.size(), 4u);
  EXPECT_EQ(rec.key_events[2].action, "help on");

  const cv::Mat frame = cv::imread(dir / "snapshot-seed1-tick-0005.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(frame.empty());
  // The help draws nothing into the snapshots: the frame is the same.
  const cv::Mat frame2 = cv::imread(dir / "snapshot-seed1-tick-0005-2.png", cv::IMREAD_COLOR);
  ASSERT_EQ(cv::countNonZero(differing(frame, frame2)), 0);
  const cv::Mat plain = read_xwd(dir / "plain.xwd"), help = read_xwd(dir / "help.xwd");
  ASSERT_FALSE(plain.empty());
  ASSERT_FALSE(help.empty());

  // The frame, exactly, somewhere on the screen.
  const cv::Point at = find_exact(plain, frame);
  ASSERT_GE(at.x, 0) << "the frame is not on the screen pixel for pixel";
  const cv::Rect area(at, frame.size());
  EXPECT_EQ(cv::countNonZero(differing(plain(area), frame)), 0);
  // Nothing else: no toolbar, no status bar (WINDOW_GUI_NORMAL), the rest of the screen black.
  cv::Mat outside = plain.clone();
  outside(area).setTo(cv::Scalar(0, 0, 0));
  EXPECT_EQ(cv::countNonZero(differing(outside, cv::Mat::zeros(plain.size(), plain.type()))), 0)
      << "pixels around the frame: the window shows more than the frame";

  // With the help: the frame with the key map's lines drawn over it, exactly, and changed only in
  // the help's box.
  cv::Mat expected = frame.clone();
  const cv::Rect box = draw_help(expected, key_help_lines());
  EXPECT_EQ(cv::countNonZero(differing(help(area), expected)), 0);
  const cv::Mat changed = differing(help(area), frame);
  EXPECT_GT(cv::countNonZero(changed), box.area() / 2);  // the box is dimmed: most of it changes
  cv::Mat changed_outside = changed.clone();
  changed_outside(box).setTo(0);
  EXPECT_EQ(cv::countNonZero(changed_outside), 0);
  // The box holds every line of the key map: it is taller than one line per key.
  EXPECT_GT(box.height, static_cast<int>(key_map().size()) * 12);
  EXPECT_LE(box.br().x, frame.cols);
}

}  // namespace
}  // namespace bc
