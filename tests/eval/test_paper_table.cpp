// The paper table (`balloon eval --table`) on a synthetic evaluation: its cells against hand-worked
// statistics, the Wilson interval from its closed form, the exact McNemar p-value from the binomial
// sum, and the structure of both formats.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/eval/paper_table.hpp"
#include "app/io/text.hpp"

namespace bc::eval {
namespace {

// Four trials of naive and ekf-pf with chosen outcomes (no episodes run).
//   ekf-pf: eps 0.10, 0.20, 0.25, 0.45 -> 3 of 4 within 0.3 m; mean 0.25, sample std
//           sqrt(0.065 / 3) = 0.147, median 0.225; reached in trials 0-2; NEES 3, 4, 5, 6 -> 4.50.
//   naive:  eps 0.50, 0.60, 0.70, 0.20 -> 1 of 4; mean 0.5, std sqrt(0.14 / 3) = 0.216, median 0.55;
//           reached in trial 3 only; no filter.
EvalResult synthetic() {
  EvalResult r;
  r.scene = "a|b";
  r.scene_file = "scenes/a.yaml";
  r.dt = 0.1;
  r.ticks = 80;
  r.catch_radius = 0.3;
  r.seed = 7;
  r.trials = 4;
  r.planners = {"naive", "ekf-pf"};
  const double eps_naive[4] = {0.5, 0.6, 0.7, 0.2}, eps_pf[4] = {0.1, 0.2, 0.25, 0.45};
  for (int i = 0; i < 4; ++i) {
    TrialResult n, p;
    n.trial = p.trial = i;
    n.seed = p.seed = 7 + static_cast<std::uint64_t>(i);
    n.planner = "naive";
    n.eps = eps_naive[i];
    n.success = n.eps <= 0.3;
    if (i == 3) n.caught_at = 70;
    p.planner = "ekf-pf";
    p.eps = eps_pf[i];
    p.success = p.eps <= 0.3;
    if (i < 3) p.caught_at = 60 + i;
    p.nees_mean = 3.0 + i;
    n.tick_ms_median = 0.1 * (i + 1);  // timings must not reach the table
    p.tick_ms_median = 0.3 * (i + 1);
    r.detail.push_back(n);
    r.detail.push_back(p);
  }
  return r;
}

// The Wilson score interval from its closed form, in percent to one decimal as the table prints it.
std::string wilson_cell(int k, int n) {
  const double z = 1.959963984540054, p = static_cast<double>(k) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2.0) / (1.0 + z2n);
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2n / (4.0 * n)) / (1.0 + z2n);
  return "[" + fmt("%.1f", 100.0 * (centre - half)) + ", " + fmt("%.1f", 100.0 * (centre + half)) + "]";
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

bool has_line(const std::string& text, const std::string& line) {
  for (const auto& l : lines(text))
    if (l == line) return true;
  return false;
}

TEST(PaperTable, TheFormatIsChosenByTheExtension) {
  EXPECT_EQ(table_format_of("results.md"), TableFormat::kMarkdown);
  EXPECT_EQ(table_format_of("dir/results.MARKDOWN"), TableFormat::kMarkdown);
  EXPECT_EQ(table_format_of("results.Tex"), TableFormat::kLatex);
  EXPECT_EQ(table_format_of("results.txt"), std::nullopt);
  EXPECT_EQ(table_format_of("md"), std::nullopt);
}

TEST(PaperTable, MarkdownRowsHoldTheHandWorkedStatistics) {
  // The closed form gives [30.1, 95.4] for 3 of 4 and, mirrored, [4.6, 69.9] for 1 of 4.
  ASSERT_EQ(wilson_cell(3, 4), "[30.1, 95.4]");
  ASSERT_EQ(wilson_cell(1, 4), "[4.6, 69.9]");
  const std::string t = paper_table_text(synthetic(), TableFormat::kMarkdown);
  EXPECT_TRUE(has_line(t, "| naive | 4 | 25.0 % | [4.6, 69.9] | 0.500 ± 0.216 | 0.550 | 25.0 % | – |")) << t;
  EXPECT_TRUE(has_line(t, "| ekf-pf | 4 | 75.0 % | [30.1, 95.4] | 0.250 ± 0.147 | 0.225 | 75.0 % | 4.50 |")) << t;
  // Exact McNemar: 3 trials only ekf-pf caught, 1 only naive: p = 2 (C(4,0) + C(4,1)) / 2^4 = 0.625.
  EXPECT_TRUE(has_line(t, "- ekf-pf vs naive: 3 trials only ekf-pf caught, 1 only naive, p = 0.625")) << t;
  // The caption names the scene (its '|' escaped, so the table keeps its columns) and the seeds.
  EXPECT_EQ(lines(t)[0].rfind("Scene a\\|b (scenes/a.yaml): 4 paired trials, trial i on seed 7 + i", 0), 0u) << t;
  // Planners in the order given, every row with the header's 8 columns.
  const auto ls = lines(t);
  int rows = 0;
  for (const auto& l : ls) {
    if (l.rfind("| ", 0) != 0) continue;
    EXPECT_EQ(std::count(l.begin(), l.end(), '|'), 9) << l;
    ++rows;
  }
  EXPECT_EQ(rows, 3);  // header and two planners
  EXPECT_LT(t.find("| naive"), t.find("| ekf-pf"));
}

TEST(PaperTable, LatexIsABooktabsTabularWithTheSameCells) {
  EvalResult r = synthetic();
  r.scene = "two\nlines";
  r.settings = {{"predictor.particles", 100}};
  const std::string t = paper_table_text(r, TableFormat::kLatex);
  const auto ls = lines(t);
  std::size_t begin = 0;
  while (begin < ls.size() && ls[begin] != "\\begin{tabular}{lrrrrrr}") {
    // Before the tabular only comments: a scene name's line break does not end one.
    EXPECT_EQ(ls[begin].rfind("%", 0), 0u) << ls[begin];
    ++begin;
  }
  ASSERT_LT(begin + 8, ls.size()) << t;
  EXPECT_EQ(ls[begin + 1], "\\toprule");
  EXPECT_EQ(ls[begin + 4], "\\midrule");
  EXPECT_NE(t.find("planner settings predictor.particles=100"), std::string::npos) << t;
  EXPECT_TRUE(has_line(t, "naive & 25.0 & [4.6, 69.9] & $0.500 \\pm 0.216$ & 0.550 & 25.0 & -- \\\\")) << t;
  EXPECT_TRUE(has_line(t, "ekf-pf & 75.0 & [30.1, 95.4] & $0.250 \\pm 0.147$ & 0.225 & 75.0 & 4.50 \\\\")) << t;
  EXPECT_EQ(ls[begin + 7], "\\bottomrule");
  EXPECT_EQ(ls[begin + 8], "\\end{tabular}");
  // Two header rows and the two planners, each with the tabular's 7 columns.
  for (std::size_t i : {begin + 2, begin + 3, begin + 5, begin + 6})
    EXPECT_EQ(std::count(ls[i].begin(), ls[i].end(), '&'), 6) << ls[i];
  EXPECT_TRUE(has_line(t, "% McNemar, ekf-pf vs naive: 3 only ekf-pf, 1 only naive, p = 0.625")) << t;
}

TEST(PaperTable, SaysWhenTheRunWasInterruptedOrIsOneShard) {
  EvalResult r = synthetic();
  r.interrupted = true;
  EXPECT_NE(paper_table_text(r, TableFormat::kMarkdown).find("INTERRUPTED, trials completed: 4"), std::string::npos);
  r.interrupted = false;
  r.shard_index = 1;
  r.shard_count = 3;
  EXPECT_NE(paper_table_text(r, TableFormat::kLatex).find("shard 1/3, 4 trials"), std::string::npos);
}

TEST(PaperTable, PValuesPrintAsTheConsoleTableDoes) {
  EXPECT_EQ(p_value_text(0.625), "0.625");
  EXPECT_EQ(p_value_text(0.001), "0.001");
  EXPECT_EQ(p_value_text(1.5e-107), "1.5e-107");
  EXPECT_EQ(p_value_text(0.0), "< 1e-300");
}

}  // namespace
}  // namespace bc::eval
