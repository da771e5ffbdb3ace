// The command line: exit codes of parsing (help and version 0, bad options 2 with one line), defaults
// shown in --help, and options reaching the commands.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app_test_util.hpp"
#include "engine/scene_loader.hpp"

namespace bc {
namespace {

using test::cli;

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(Cli, HelpAndVersionExitZero) {
  const test::CliResult v = cli({"--version"});
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("balloon ", 0), 0u) << v.out;
  const test::CliResult h = cli({"run", "--help"});
  EXPECT_EQ(h.code, 0);
  // Defaults are shown.
  EXPECT_NE(h.out.find("--planner NAME=ekf-pf"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("--seed N=1"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("--width PX:INT in [64 - 4096]=800"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("--no-estimate"), std::string::npos);
  EXPECT_EQ(cli({"replay", "--help"}).code, 0);
  EXPECT_EQ(cli({"scene", "check", "--help"}).code, 0);
}

TEST(Cli, BadOptionsExitTwoWithOneLine) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{}, {"fly"}, {"run"}, {"run", "--scene", "x.yaml", "--bogus"},
        {"run", "--scene", "x.yaml", "--seed", "-1"}, {"run", "--scene", "x.yaml", "--seed", "0x10"},
        {"run", "--scene", "x.yaml", "--png-every", "-3"}, {"run", "--scene", "x.yaml", "--codec", "h265"},
        {"replay"}, {"scene"}, {"scene", "check"}}) {
    const test::CliResult r = cli(args);
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    EXPECT_EQ(r.code, 2) << joined;
    EXPECT_EQ(lines(r.err), 1) << joined << ": " << r.err;
    EXPECT_EQ(r.out, "") << joined;
  }
}

TEST(Cli, RunsTheSubcommandsWithTheParsedOptions) {
  test::ScratchDir dir;
  Scene s = paper_scene();
  s.name = "tiny";
  s.duration = 0.3;
  std::ofstream(dir / "tiny.yaml") << scene_to_yaml(s);
  const test::CliResult check = cli({"scene", "check", dir / "tiny.yaml"});
  EXPECT_EQ(check.code, 0);
  EXPECT_NE(check.out.find("3 ticks"), std::string::npos) << check.out;

  const test::CliResult run = cli({"run", "--scene", dir / "tiny.yaml", "--planner", "naive", "--seed", "18446744073709551615",
                             "--png", dir / "png", "--width", "128", "--height", "96", "--quiet"});
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("scene=tiny planner=naive seed=18446744073709551615 "), std::string::npos) << run.out;
  EXPECT_EQ(run.err, "");
  EXPECT_EQ(dir.files(), (std::vector<std::string>{"png", "png/tick-0003.png", "tiny.yaml"}));
}

}  // namespace
}  // namespace bc
