#pragma once
// `balloon eval --csv F.csv`: one row per (trial, planner) with a header row, every number in its
// shortest round-trip form (app/io/number_text.hpp), an undefined one (no reach, no filter) empty.
#include <string>

#include "app/eval/result.hpp"

namespace bc::eval {

std::string csv_text(const EvalResult& result);

}  // namespace bc::eval
