#include "app/eval/stats.hpp"

#include <algorithm>
#include <cmath>

namespace bc::eval {

std::pair<double, double> wilson_interval(int successes, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(successes) / nn;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  // At k = 0 (k = n) the bound is 0 (1) exactly; rounding would otherwise leave 1e-17 outside [0, 1].
  const double lo = successes <= 0 ? 0.0 : std::max(0.0, centre - half);
  const double hi = successes >= n ? 1.0 : std::min(1.0, centre + half);
  return {lo, hi};
}

double mcnemar_exact_p(int b, int c) {
  const int n = b + c;
  if (n <= 0) return 1.0;
  const int m = std::min(b, c);
  // log t_k of t_k = C(n, k) / 2^n, by the ratio t_k / t_{k-1} = (n - k + 1) / k: no lgamma, no
  // factorial overflow. For k <= m <= n / 2 the terms increase, so t_m is the largest and the sum is
  // t_m * sum exp(log t_k - log t_m) with every exponent <= 0.
  std::vector<double> log_t(static_cast<std::size_t>(m) + 1);
  log_t[0] = -static_cast<double>(n) * std::log(2.0);
  for (int k = 1; k <= m; ++k)
    log_t[static_cast<std::size_t>(k)] =
        log_t[static_cast<std::size_t>(k) - 1] + std::log(static_cast<double>(n - k + 1) / static_cast<double>(k));
  const double top = log_t.back();
  double s = 0.0;
  for (int k = m; k >= 0; --k) s += std::exp(log_t[static_cast<std::size_t>(k)] - top);  // small terms last
  const double log_p = std::log(2.0) + top + std::log(s);
  return log_p >= 0.0 ? 1.0 : std::exp(log_p);
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double stddev(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace bc::eval

namespace bc::eval {

Calibration calibration(const std::vector<std::pair<double, bool>>& forecasts) {
  Calibration c;
  std::array<double, kCalibrationBins> p_sum{}, y_sum{};
  double sq = 0.0, y_all = 0.0;
  for (const auto& [p, y] : forecasts) {
    if (!(p >= 0.0 && p <= 1.0)) continue;
    const int k = std::min(static_cast<int>(p * kCalibrationBins), kCalibrationBins - 1);
    const double yy = y ? 1.0 : 0.0;
    ++c.n;
    ++c.bins[static_cast<std::size_t>(k)].n;
    p_sum[static_cast<std::size_t>(k)] += p;
    y_sum[static_cast<std::size_t>(k)] += yy;
    sq += (p - yy) * (p - yy);
    y_all += yy;
  }
  if (c.n == 0) {
    c.success_rate = c.brier = c.brier_constant = c.ece = kNaN;
    for (auto& b : c.bins) b.p_mean = b.success_rate = kNaN;
    return c;
  }
  const double n = static_cast<double>(c.n);
  c.success_rate = y_all / n;
  c.brier = sq / n;
  c.brier_constant = c.success_rate * (1.0 - c.success_rate);
  c.ece = 0.0;
  for (std::size_t k = 0; k < c.bins.size(); ++k) {
    CalibrationBin& b = c.bins[k];
    if (b.n == 0) {
      b.p_mean = b.success_rate = kNaN;
      continue;
    }
    b.p_mean = p_sum[k] / b.n;
    b.success_rate = y_sum[k] / b.n;
    c.ece += (b.n / n) * std::abs(b.p_mean - b.success_rate);
  }
  return c;
}

}  // namespace bc::eval
