// `balloon play --window` for real: the built `balloon` program under a virtual X display
// (xvfb-run), with a script that pauses, toggles an overlay, resumes and quits: it must open the
// window, show the frames at real time, take the keys and exit 0 with a complete log.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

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

}  // namespace
}  // namespace bc
