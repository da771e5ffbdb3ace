#pragma once
// The q-quantile of a list, shared by the episode's tick-time summary, the evaluation's statistics and
// the benchmarks: one definition, so that their medians agree.
#include <vector>

namespace bc {

// The q-quantile (q clamped to [0, 1]) by linear interpolation between order statistics
// (Hyndman-Fan type 7, the default of R and NumPy): position q (n - 1) in the sorted list. NaN for an
// empty list.
double percentile(std::vector<double> v, double q);

}  // namespace bc
