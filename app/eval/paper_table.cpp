#include "app/eval/paper_table.hpp"

#include <cctype>
#include <cmath>
#include <sstream>
#include <vector>

#include "app/eval/eval_files.hpp"
#include "app/io/text.hpp"
#include "app/sim/planner_overrides.hpp"

namespace bc::eval {
namespace {

// What a report cell holds for a number that does not exist (no filter, no episode).
constexpr const char* kNone = "–";

// Control characters would break a row or a comment line. (one_line, app/io/text.hpp, maps only
// line breaks, which is enough for a message but not for a vertical tab in a table.)
std::string single_line(const std::string& s) {
  std::string out;
  for (const char c : s) out += std::iscntrl(static_cast<unsigned char>(c)) ? ' ' : c;
  return out;
}

std::string markdown_escaped(const std::string& s) {
  std::string out;
  for (const char c : single_line(s)) {
    if (c == '|' || c == '\\' || c == '*' || c == '_' || c == '`') out += '\\';
    out += c;
  }
  return out;
}

std::string latex_escaped(const std::string& s) {
  std::string out;
  for (const char c : single_line(s)) {
    switch (c) {
      case '\\': out += "\\textbackslash{}"; break;
      case '~': out += "\\textasciitilde{}"; break;
      case '^': out += "\\textasciicircum{}"; break;
      case '&': case '%': case '$': case '#': case '_': case '{': case '}':
        out += '\\';
        out += c;
        break;
      default: out += c;
    }
  }
  return out;
}

std::string percent(double v) { return cell("%.1f", 100.0 * v); }

// The caption: what ran, in words that read the same in both formats.
std::string caption(const EvalResult& r) {
  std::ostringstream os;
  const int done = r.trials_completed();
  os << "Scene " << r.scene;
  if (!r.scene_file.empty()) os << " (" << r.scene_file << ")";
  os << ": " << r.trials << " paired trials, trial i on seed " << r.seed << " + i for every planner; T = "
     << r.ticks << " ticks of " << cell("%g", r.dt) << " s; success: the final distance at most "
     << cell("%g", r.catch_radius) << " m";
  if (r.shard_count > 1) os << "; shard " << r.shard_index << "/" << r.shard_count << ", " << done << " trials";
  if (!r.settings.empty()) os << "; planner settings " << overrides_text(r.settings);
  if (r.interrupted) os << "; INTERRUPTED, trials completed: " << done;
  os << ".";
  return os.str();
}

struct Row {
  std::string planner, n, success, ci, eps, median, reached, nees;
};

std::vector<Row> rows(const EvalResult& r, TableFormat f) {
  std::vector<Row> out;
  const bool tex = f == TableFormat::kLatex;
  for (const PlannerStats& s : planner_stats(r)) {
    Row row;
    row.planner = tex ? latex_escaped(s.planner) : markdown_escaped(s.planner);
    row.n = std::to_string(s.episodes);
    row.success = percent(s.success_rate) + (tex ? "" : " %");
    row.ci = "[" + percent(s.success_ci95.first) + ", " + percent(s.success_ci95.second) + "]";
    const std::string mean = cell("%.3f", s.eps_mean), sd = cell("%.3f", s.eps_std);
    row.eps = tex ? "$" + mean + " \\pm " + sd + "$" : mean + " ± " + sd;
    row.median = cell("%.3f", s.eps_median);
    row.reached = percent(s.reach_rate) + (tex ? "" : " %");
    row.nees = std::isfinite(s.nees_mean) ? cell("%.2f", s.nees_mean) : (tex ? "--" : kNone);
    out.push_back(row);
  }
  return out;
}

std::string markdown(const EvalResult& r) {
  std::ostringstream os;
  os << markdown_escaped(caption(r)) << "\n\n";
  os << "| planner | n | success | 95 % Wilson | ε mean ± std (m) | ε median (m) | reached | mean NEES |\n";
  os << "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Row& x : rows(r, TableFormat::kMarkdown))
    os << "| " << x.planner << " | " << x.n << " | " << x.success << " | " << x.ci << " | " << x.eps << " | "
       << x.median << " | " << x.reached << " | " << x.nees << " |\n";
  const auto mc = mcnemar_pairs(r);
  if (!mc.empty()) {
    os << "\nMcNemar's exact test on success, paired by trial (two-sided):\n\n";
    for (const auto& m : mc)
      os << "- " << markdown_escaped(m.a) << " vs " << markdown_escaped(m.b) << ": " << m.a_only << " trials only "
         << markdown_escaped(m.a) << " caught, " << m.b_only << " only " << markdown_escaped(m.b) << ", p = "
         << p_value_text(m.p_value) << "\n";
  }
  os << "\nε: the end effector's distance to the balloon at the final tick; reached: ever within the catch "
        "radius; NEES: the EKF's mean normalised estimation error squared (4 for a consistent filter).\n";
  const auto cal = planner_calibration(r);
  if (!cal.empty()) {
    os << "\nCalibration of p_catch, the planner's forecast of a catch, against success at T (ECE over "
       << kCalibrationBins << " equal-width bins; constant: the Brier score of forecasting the success rate):\n\n";
    os << "| planner | at tick | n | Brier | constant | ECE |\n|---|---:|---:|---:|---:|---:|\n";
    for (const auto& c : cal)
      for (std::size_t k = 0; k < c.at.size(); ++k)
        os << "| " << markdown_escaped(c.planner) << " | " << kCalibrationTickNames[k] << " = " << c.ticks[k] << " | "
           << c.at[k].n << " | " << cell("%.4f", c.at[k].brier) << " | " << cell("%.4f", c.at[k].brier_constant) << " | "
           << cell("%.3f", c.at[k].ece) << " |\n";
  }
  return os.str();
}

std::string latex(const EvalResult& r) {
  std::ostringstream os;
  os << "% balloon eval. Needs \\usepackage{booktabs}.\n";
  os << "% " << single_line(caption(r)) << "\n";
  // Two header rows and no n column (the caption has the trial count): the table then fits the text
  // width of an article in \\small.
  os << "\\begin{tabular}{lrrrrrr}\n\\toprule\n";
  os << "Planner & Success & 95\\,\\% Wilson & $\\varepsilon$ (m) & $\\varepsilon$ (m) & Reached & Mean \\\\\n";
  os << " & (\\%) & interval (\\%) & mean $\\pm$ std & median & (\\%) & NEES \\\\\n\\midrule\n";
  for (const Row& x : rows(r, TableFormat::kLatex))
    os << x.planner << " & " << x.success << " & " << x.ci << " & " << x.eps << " & " << x.median << " & " << x.reached
       << " & " << x.nees << " \\\\\n";
  os << "\\bottomrule\n\\end{tabular}\n";
  for (const auto& m : mcnemar_pairs(r))
    os << "% McNemar, " << latex_escaped(m.a) << " vs " << latex_escaped(m.b) << ": " << m.a_only << " only "
       << latex_escaped(m.a) << ", " << m.b_only << " only " << latex_escaped(m.b) << ", p = " << p_value_text(m.p_value)
       << "\n";
  for (const auto& c : planner_calibration(r))
    for (std::size_t k = 0; k < c.at.size(); ++k)
      os << "% p_catch of " << latex_escaped(c.planner) << " at tick " << kCalibrationTickNames[k] << " = " << c.ticks[k]
         << ": Brier " << cell("%.4f", c.at[k].brier) << " (constant " << cell("%.4f", c.at[k].brier_constant)
         << "), ECE " << cell("%.3f", c.at[k].ece) << ", n = " << c.at[k].n << "\n";
  return os.str();
}

}  // namespace

std::optional<TableFormat> table_format_of(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".md" || ext == ".markdown") return TableFormat::kMarkdown;
  if (ext == ".tex") return TableFormat::kLatex;
  return std::nullopt;
}

std::string p_value_text(double p) {
  if (p >= 0.001) return cell("%.3f", p);
  if (p > 0) return cell("%.2g", p);
  return "< 1e-300";
}

std::string paper_table_text(const EvalResult& result, TableFormat format) {
  return format == TableFormat::kLatex ? latex(result) : markdown(result);
}

}  // namespace bc::eval
