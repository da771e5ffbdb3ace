// The lean start (docs/architecture.md, app/draw_api.hpp), on the real `balloon` binary: the commands
// that draw nothing load no OpenCV library at all, the ones that draw load the drawing module beside
// the executable, and without the module the drawing fails with a clear error and leaves nothing
// behind while everything else still works.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>

#include "scratch_dir.hpp"

#ifndef BC_BALLOON_EXE
#error "BC_BALLOON_EXE (the balloon binary's path) must be defined by the build"
#endif

namespace bc {
namespace {
namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr together
};

// `exe args` through the shell, with LD_DEBUG=files: the dynamic loader names on stderr every shared
// object it opens, at start and by dlopen.
Result run_traced(const std::string& exe, const std::string& args) {
  const std::string command = "cd '" BC_SOURCE_DIR "' && LD_DEBUG=files '" + exe + "' " + args + " 2>&1";
  Result r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0;) r.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

bool loaded(const Result& r, const std::string& library) {
  return r.output.find("file=" + library) != std::string::npos;
}


class NothingDrawn : public ::testing::TestWithParam<const char*> {};

TEST_P(NothingDrawn, LoadsNoOpenCvLibrary) {
  const Result r = run_traced(BC_BALLOON_EXE, GetParam());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(loaded(r, "libyaml-cpp")) << "LD_DEBUG=files traced nothing: " << r.output.substr(0, 2000);
  EXPECT_FALSE(loaded(r, "libopencv")) << r.output.substr(0, 4000);
  EXPECT_EQ(r.output.find("balloon-draw"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Commands, NothingDrawn,
                         ::testing::Values("--version", "scene check assets/scenes/paper.yaml", "settings",
                                           "run --scene assets/scenes/paper.yaml --seed 1 --quiet",
                                           "eval --scene assets/scenes/paper.yaml --trials 2 --planners naive",
                                           "play --scene assets/scenes/paper.yaml --keys assets/keys/manual-catch.keys --quiet"));

TEST(LeanStart, APngRunLoadsTheDrawingModuleBesideTheExecutable) {
  test::ScratchDir dir;
  const Result r = run_traced(BC_BALLOON_EXE, "run --scene assets/scenes/paper.yaml --seed 1 --quiet --png '" +
                                                  dir / "png" + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string module = (fs::path(BC_BALLOON_EXE).parent_path() / "balloon-draw.so").string();
  EXPECT_TRUE(loaded(r, module)) << r.output.substr(0, 4000);
  EXPECT_TRUE(loaded(r, "libopencv_imgcodecs"));
  EXPECT_TRUE(fs::exists(dir / "png/tick-0080.png"));
}

TEST(LeanStart, WithoutTheModuleDrawingFailsClearlyAndLeavesNothing) {
  test::ScratchDir dir;
  const std::string exe = dir / "balloon";
  fs::copy_file(BC_BALLOON_EXE, exe);
  // What draws nothing still works.
  EXPECT_EQ(run_traced(exe, "scene check assets/scenes/paper.yaml").code, 0);
  const Result r = run_traced(exe, "run --scene assets/scenes/paper.yaml --seed 1 --quiet --png '" + dir / "png" +
                                       "' --log '" + dir / "run.jsonl" + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("balloon run: the drawing module (needed for video, PNG files, the plot and the window) "
                          "is missing: looked for " + dir / "balloon-draw.so"),
            std::string::npos)
      << r.output.substr(r.output.size() > 3000 ? r.output.size() - 3000 : 0);
  EXPECT_FALSE(fs::exists(dir / "png"));
  EXPECT_FALSE(fs::exists(dir / "run.jsonl"));
  // The evaluation writes its other outputs and names the plot it could not write.
  const Result e = run_traced(exe, "eval --scene assets/scenes/paper.yaml --trials 2 --planners naive --json '" +
                                       dir / "e.json" + "' --plot '" + dir / "e.png" + "'");
  EXPECT_EQ(e.code, 1);
  EXPECT_NE(e.output.find("balloon eval: cannot write " + dir / "e.png" + ": the drawing module"), std::string::npos)
      << e.output.substr(e.output.size() > 3000 ? e.output.size() - 3000 : 0);
  EXPECT_TRUE(fs::exists(dir / "e.json"));
  EXPECT_FALSE(fs::exists(dir / "e.png"));
}

}  // namespace
}  // namespace bc
