// The command line: exit codes of parsing (help and version 0, bad options 2 with one line), defaults
// shown in --help, and options reaching the commands.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app_test_util.hpp"
#include "app/recorder.hpp"
#include "engine/scene_loader.hpp"
#include "planning/planners/planner_settings.hpp"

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

TEST(Cli, SettingsListsEverySettingWithItsDefault) {
  const test::CliResult r = cli({"settings"});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(lines(r.out), static_cast<int>(planner_parameters().size())) << r.out;
  EXPECT_NE(r.out.find("solver.iterations            5         [1, 1000]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("predictor.particles          300"), std::string::npos) << r.out;
}

TEST(Cli, BadSetItemsExitTwoWithOneLineNamingTheItem) {
  test::ScratchDir dir;
  Scene s = paper_scene();
  s.duration = 0.2;
  std::ofstream(dir / "tiny.yaml") << scene_to_yaml(s);
  const std::string scene = dir / "tiny.yaml";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"run", "--scene", scene, "--set", "solver.iteration=7"},
       "balloon run: --set 'solver.iteration=7': unknown setting 'solver.iteration' (did you mean 'solver.iterations'?)"},
      {{"run", "--scene", scene, "--set", "solver.iterations"}, "expected NAME=VALUE"},
      {{"run", "--scene", scene, "--set", "solver.iterations=7x"}, "'7x' is not a number"},
      {{"run", "--scene", scene, "--set", "solver.iterations=nan"}, "'nan' is not a number"},
      {{"run", "--scene", scene, "--set", "solver.iterations=2.5"}, "solver.iterations: 2.5 is not a whole number"},
      {{"run", "--scene", scene, "--set", "cost.w_reach=1", "--set", "cost.w_reach=2"}, "cost.w_reach: given twice"},
      {{"eval", "--scene", scene, "--trials", "1", "--set", "predictor.particles=0"},
       "balloon eval: --set 'predictor.particles=0': predictor.particles: 0 is out of range"},
      {{"play", "--scene", scene, "--set", "x=1"}, "balloon play: --set 'x=1': unknown setting 'x'"},
  };
  for (const auto& [args, needle] : cases) {
    const test::CliResult r = cli(args);
    EXPECT_EQ(r.code, 2) << needle;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
  }
  EXPECT_EQ(dir.files(), std::vector<std::string>{"tiny.yaml"});
}

TEST(Cli, SetReachesTheEpisodeAndItsLog) {
  test::ScratchDir dir;
  Scene s = paper_scene();
  s.duration = 0.3;
  std::ofstream(dir / "tiny.yaml") << scene_to_yaml(s);
  const test::CliResult r = cli({"run", "--scene", dir / "tiny.yaml", "--quiet", "--log", dir / "a.jsonl", "--set",
                                 "predictor.particles=25", "--set", "cost.reach_max=0.55"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(dir / "a.jsonl");
  std::string header;
  std::getline(in, header);
  EXPECT_NE(header.find(R"("planner":{"name":"ekf-pf","settings":{"predictor.particles":25,"cost.reach_max":0.55}})"),
            std::string::npos)
      << header;
  // Read back (as an object: its keys in whatever order the reader keeps).
  const Recording rec = read_log(dir / "a.jsonl");
  EXPECT_EQ(rec.records.size(), 4u);
  EXPECT_EQ(nlohmann::json::parse(rec.header.planner_settings_json),
            nlohmann::json::parse(R"({"predictor.particles":25,"cost.reach_max":0.55})"));
  // The particles of the log's ticks are not written without --particles; the count reached the
  // predictor all the same: the episode differs from the default one.
  s.duration = 1.0;  // the filter starts after the first observations: give the predictor a few ticks
  std::ofstream(dir / "short.yaml") << scene_to_yaml(s);
  const auto epsilon = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"run", "--scene", dir / "short.yaml", "--quiet", "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const test::CliResult j = cli(args);
    EXPECT_EQ(j.code, 0) << j.err;
    return nlohmann::json::parse(j.out)["epsilon"].get<double>();
  };
  EXPECT_NE(epsilon({"--set", "predictor.particles=25"}), epsilon({}));
  // Without --quiet the run says what it changed.
  const test::CliResult loud = cli({"run", "--scene", dir / "short.yaml", "--set", "predictor.particles=25"});
  EXPECT_NE(loud.err.find("planner settings: predictor.particles=25 (the rest at their defaults)\n"), std::string::npos)
      << loud.err;
  EXPECT_EQ(epsilon({"--set", "predictor.particles=300"}), epsilon({}));
}

}  // namespace
}  // namespace bc
