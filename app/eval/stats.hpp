#pragma once
// The statistics of an evaluation (docs/evaluation.md): pure functions, no I/O.
//   Wilson score interval for a success rate (Wilson 1927), better than the normal interval near 0 and 1;
//   McNemar's exact test on paired successes: the two-sided binomial test of the discordant pairs.
// Undefined values (the mean of nothing, the std of one value) are NaN, written as null in JSON.
#include <array>
#include <limits>
#include <utility>
#include <vector>

#include "app/sim/percentile.hpp"

namespace bc::eval {

// An undefined value (written as null in JSON).
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// z for a two-sided 95 % interval: Phi^-1(0.975).
constexpr double kZ95 = 1.959963984540054;

// The Wilson score interval [lo, hi] for `successes` of `n` (0 <= successes <= n), clamped to [0, 1].
// n == 0 gives [0, 1]: nothing is known.
std::pair<double, double> wilson_interval(int successes, int n, double z = kZ95);

// McNemar's exact test on paired binary outcomes. b: pairs where only the first succeeded, c: where
// only the second did. Two-sided: p = min(1, 2 sum_{k <= min(b,c)} C(b+c, k) / 2^(b+c)), summed in log
// space so that b + c in the millions neither overflows nor loses the small terms. b + c == 0 gives 1.
double mcnemar_exact_p(int b, int c);

// The calibration of probability forecasts p_i of binary outcomes y_i (Brier 1950; the expected
// calibration error of Naeini et al. 2015 over kCalibrationBins equal-width bins of p: bin k holds
// k/10 <= p < (k+1)/10, the last one p = 1 too).
//   brier = mean (p_i - y_i)^2;  brier_constant = rate (1 - rate), the Brier score of the constant
//   forecast p = rate (the in-sample success rate);  ece = sum_k (n_k / n) |mean_k p - mean_k y|.
// Forecasts outside [0, 1] or NaN are not counted. NaN where undefined (no forecasts, an empty bin).
constexpr int kCalibrationBins = 10;
struct CalibrationBin {
  int n = 0;
  double p_mean = 0.0;           // mean forecast in the bin
  double success_rate = 0.0;     // observed share of catches in the bin
};
struct Calibration {
  int n = 0;
  double success_rate = 0.0;
  double brier = 0.0;
  double brier_constant = 0.0;
  double ece = 0.0;
  std::array<CalibrationBin, kCalibrationBins> bins;
};
Calibration calibration(const std::vector<std::pair<double, bool>>& forecasts);

// Arithmetic mean; NaN for an empty list.
double mean(const std::vector<double>& v);
// Sample standard deviation (divisor n - 1); NaN for fewer than two values.
double stddev(const std::vector<double>& v);
// percentile (app/sim/percentile.hpp): type 7 quantiles, NaN for an empty list.
using bc::percentile;
inline double median(std::vector<double> v) { return percentile(std::move(v), 0.5); }

}  // namespace bc::eval
