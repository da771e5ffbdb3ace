#pragma once
// `balloon eval --table F.md | F.tex`: the results as a table to paste into a paper or a report, in
// Markdown or in LaTeX (booktabs). Only the trials' outcomes go in, never their timings, so the file
// is the same for any --jobs, any sharding and any machine (docs/evaluation.md).
#include <optional>
#include <string>

#include "app/eval/result.hpp"

namespace bc::eval {

enum class TableFormat { kMarkdown, kLatex };

// The format a file name asks for by its extension (.md, .markdown; .tex; any case), or none.
std::optional<TableFormat> table_format_of(const std::string& path);

// A p-value as the reports print it: 0.005, 1.5e-107, "< 1e-300" for one that underflows.
std::string p_value_text(double p);

// A caption line (scene, trials, seeds, settings), one row per planner (success with its 95 % Wilson
// interval, mean and std of epsilon, its median, the share reached, the EKF's mean NEES) and the
// McNemar tests of the printed table.
std::string paper_table_text(const EvalResult& result, TableFormat format);

}  // namespace bc::eval
