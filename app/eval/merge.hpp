#pragma once
// The merge of `balloon eval merge` (docs/evaluation.md): the shards of one evaluation, run apart
// (`--shard I/N`), combined into the result an unsharded run gives, timings aside.
#include <string>
#include <vector>

#include "app/eval/result.hpp"

namespace bc::eval {

// Combines shards: throws std::invalid_argument with a one-line message if they disagree on scene,
// seed, planners or trial count, if one was interrupted, or if they do not cover every trial exactly
// once. `names` (the files, for messages) is parallel to `shards`.
EvalResult merge_results(const std::vector<EvalResult>& shards, const std::vector<std::string>& names);

}  // namespace bc::eval
