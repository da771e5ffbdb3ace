#pragma once
// `balloon eval compare A.json B.json` (docs/evaluation.md, Ablations): two evaluations of the same
// scene on the same seeds, run with different planner settings (or builds), paired trial by trial.
// Per planner in both: the success rates, the trials only one of them caught and McNemar's exact
// test on those, and the mean paired difference of epsilon with its 95 % interval.
#include <iosfwd>
#include <string>
#include <vector>

#include "app/eval/result.hpp"

namespace bc {
namespace eval {

struct PlannerComparison {
  std::string planner;
  int pairs = 0;                  // trials of this planner in both files
  int a_successes = 0, b_successes = 0;
  int a_only = 0, b_only = 0;     // caught in one file and missed in the other ("lost" / "gained")
  double p_value = 1.0;           // McNemar's exact test on a_only against b_only
  double eps_a_mean = 0.0, eps_b_mean = 0.0;  // m
  // The mean of eps_B - eps_A over the pairs and its 95 % interval, mean +- z sd / sqrt(n) (NaN
  // for fewer than two pairs).
  double eps_diff_mean = 0.0, eps_diff_lo = 0.0, eps_diff_hi = 0.0;
};

struct Comparison {
  std::string a_name, b_name;     // the files, as given
  std::vector<SettingOverride> a_settings, b_settings;
  std::string scene;
  std::uint64_t seed = 0;
  std::vector<PlannerComparison> planners;  // those in both, in A's order
};

// Pairs the trials of a and b. Throws std::invalid_argument with a one-line message when they do
// not pair: another scene (compared as scene_yaml), another first seed, no planner in common, or a
// planner with no trial in common.
Comparison compare_results(const EvalResult& a, const EvalResult& b, const std::string& a_name,
                           const std::string& b_name);

// The printed comparison: a header naming both files and their settings, one row per planner.
std::string comparison_text(const Comparison& c);

}  // namespace eval

// The command: the comparison on `out`; a file that cannot be read or paired is one line on `err`
// and exit 2.
int eval_compare_command(const std::string& a_path, const std::string& b_path, std::ostream& out, std::ostream& err);

}  // namespace bc
