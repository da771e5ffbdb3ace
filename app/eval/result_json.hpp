#pragma once
// The evaluation's JSON document (docs/eval-format.md), written by `balloon eval --json` and
// `balloon eval merge --json`, read by merge and compare.
#include <string>

#include "app/eval/result.hpp"

namespace bc::eval {

// The document, with the aggregates (planner_stats, mcnemar_pairs) beside the detail.
std::string to_json_text(const EvalResult& result);
// Its reader: throws std::runtime_error with a one-line message naming `source` and the field when
// the text is not an evaluation JSON.
EvalResult parse_result(const std::string& text, const std::string& source);

}  // namespace bc::eval
