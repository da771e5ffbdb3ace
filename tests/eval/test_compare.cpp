// `balloon eval compare`: two evaluations paired trial by trial, against counts and a paired
// interval worked by hand.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "app/eval/compare.hpp"
#include "app/eval/result_json.hpp"

namespace bc {
namespace {

namespace fs = std::filesystem;
using eval::EvalResult;
using eval::TrialResult;

// One planner's trials with the given outcomes and epsilons, on seeds 7 + i.
EvalResult result(const std::vector<bool>& success, const std::vector<double>& eps,
                  const std::vector<std::string>& planners = {"naive"}) {
  EvalResult r;
  r.scene = "paper";
  r.scene_yaml = "name: paper\n";
  r.seed = 7;
  r.trials = static_cast<int>(success.size());
  r.planners = planners;
  for (std::size_t i = 0; i < success.size(); ++i) {
    for (const std::string& p : planners) {
      TrialResult t;
      t.trial = static_cast<int>(i);
      t.seed = 7 + i;
      t.planner = p;
      t.success = success[i];
      t.eps = eps[i];
      r.detail.push_back(t);
    }
  }
  return r;
}

const std::vector<bool> kA = {true, true, false, false, true, false}, kB = {true, false, true, true, true, true};
const std::vector<double> kEpsA = {0.1, 0.2, 0.5, 0.6, 0.1, 0.7}, kEpsB = {0.1, 0.4, 0.2, 0.2, 0.2, 0.1};

TEST(EvalCompare, CountsTheDiscordantPairsAndTheirExactTest) {
  const eval::Comparison c = eval::compare_results(result(kA, kEpsA), result(kB, kEpsB), "a.json", "b.json");
  ASSERT_EQ(c.planners.size(), 1u);
  const eval::PlannerComparison& p = c.planners[0];
  EXPECT_EQ(p.pairs, 6);
  EXPECT_EQ(p.a_successes, 3);
  EXPECT_EQ(p.b_successes, 5);
  EXPECT_EQ(p.a_only, 1);  // trial 1
  EXPECT_EQ(p.b_only, 3);  // trials 2, 3, 5
  // Two-sided binomial test of 1 against 3: 2 (C(4,0) + C(4,1)) / 2^4.
  EXPECT_NEAR(p.p_value, 2.0 * (1 + 4) / 16.0, 1e-12);
}

TEST(EvalCompare, GivesThePairedMeanDifferenceOfEpsilonWithItsInterval) {
  const eval::PlannerComparison p =
      eval::compare_results(result(kA, kEpsA), result(kB, kEpsB), "a.json", "b.json").planners[0];
  // d = eps_B - eps_A = [0, 0.2, -0.3, -0.4, 0.1, -0.6]: mean -1/6; sum of squared deviations
  // 0.493333, so sd = sqrt(0.493333 / 5) = 0.314113 and the half-width 1.959964 * 0.314113 / sqrt(6).
  EXPECT_NEAR(p.eps_a_mean, 2.2 / 6, 1e-12);
  EXPECT_NEAR(p.eps_b_mean, 1.2 / 6, 1e-12);
  EXPECT_NEAR(p.eps_diff_mean, -1.0 / 6, 1e-12);
  EXPECT_NEAR(p.eps_diff_lo, -1.0 / 6 - 0.251338, 1e-5);
  EXPECT_NEAR(p.eps_diff_hi, -1.0 / 6 + 0.251338, 1e-5);
}

TEST(EvalCompare, PairsOnlyTheTrialsAndPlannersBothHave) {
  EvalResult b = result(kB, kEpsB, {"naive", "oracle"});
  b.detail.erase(b.detail.begin() + 10, b.detail.end());  // trial 5 of both planners gone
  const eval::Comparison c = eval::compare_results(result(kA, kEpsA, {"ekf", "naive"}), b, "a.json", "b.json");
  ASSERT_EQ(c.planners.size(), 1u);
  EXPECT_EQ(c.planners[0].planner, "naive");
  EXPECT_EQ(c.planners[0].pairs, 5);
  EXPECT_EQ(c.planners[0].b_only, 2);
}

TEST(EvalCompare, RefusesResultsThatDoNotPair) {
  const auto refused = [](const EvalResult& a, const EvalResult& b) {
    try {
      eval::compare_results(a, b, "a.json", "b.json");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EvalResult other_scene = result(kB, kEpsB);
  other_scene.scene_yaml = "name: gusty\n";
  EXPECT_NE(refused(result(kA, kEpsA), other_scene).find("b.json: scene differs"), std::string::npos);
  EvalResult other_seed = result(kB, kEpsB);
  other_seed.seed = 8;
  EXPECT_NE(refused(result(kA, kEpsA), other_seed).find("first seed 8 differs from a.json's 7"), std::string::npos);
  EXPECT_NE(refused(result(kA, kEpsA), result(kB, kEpsB, {"oracle"})).find("no planner in common"), std::string::npos);
}

TEST(EvalCompare, TheCommandPrintsBothFilesSettingsAndRefusesAnUnreadableOne) {
  const fs::path dir = fs::temp_directory_path() / ("bc-compare-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  EvalResult a = result(kA, kEpsA), b = result(kB, kEpsB);
  b.settings = {{"solver.end_ticks", 0}};
  std::ofstream(dir / "a.json") << eval::to_json_text(a);
  std::ofstream(dir / "b.json") << eval::to_json_text(b);
  std::ostringstream out, err;
  ASSERT_EQ(eval_compare_command(dir / "a.json", dir / "b.json", out, err), 0) << err.str();
  EXPECT_NE(out.str().find("(the default settings)"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("(--set solver.end_ticks=0)"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("naive        6      50.0%      83.3%       1       3       0.62"), std::string::npos)
      << out.str();
  std::ostringstream out2, err2;
  EXPECT_EQ(eval_compare_command(dir / "a.json", dir / "missing.json", out2, err2), 2);
  EXPECT_EQ(err2.str(), "balloon eval compare: " + (dir / "missing.json").string() + ": cannot read\n");
  EXPECT_EQ(out2.str(), "");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace bc
