#pragma once
// The summary `balloon eval` and `balloon eval merge` print (docs/evaluation.md): the run, a row per
// planner (Table III of the paper and more: reach, collisions, NEES, timings), the McNemar tests and
// the wall-clock rate.
#include <string>

#include "app/eval/result.hpp"

namespace bc::eval {

std::string table_text(const EvalResult& result);

}  // namespace bc::eval
