#include "planning/estimation/catch_probability.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace bc {

double disc_probability(double offset, double radius, double sigma) {
  const double a = std::abs(offset);
  if (!(std::isfinite(a) && std::isfinite(radius) && std::isfinite(sigma)) || radius < 0.0 || sigma < 0.0)
    return std::numeric_limits<double>::quiet_NaN();
  if (sigma == 0.0) return a <= radius ? 1.0 : 0.0;
  // Beyond 9 sigma from the circle the answer is 0 or 1 to within 1e-18.
  if (a - radius > 9.0 * sigma) return 0.0;
  if (radius - a > 9.0 * sigma) return 1.0;
  const double mu = a * a / (2.0 * sigma * sigma);     // half the noncentrality
  const double beta = radius * radius / (2.0 * sigma * sigma);
  if (beta > 200.0) {
    // A circle much larger than sigma, the offset within 9 sigma of its edge: the radial distance is
    // near normal, with mean sqrt(a^2 + sigma^2) to second order.
    const double z = (radius - std::sqrt(a * a + sigma * sigma)) / sigma;
    return 0.5 * std::erfc(-z / std::sqrt(2.0));
  }
  // P = sum_j Poisson(j; mu) P(chi^2_{2j+2} <= 2 beta), and P(chi^2_{2j+2} <= 2 beta) =
  // 1 - e^-beta sum_{k<=j} beta^k / k!. Here mu <= (sqrt(beta) + 9 / sqrt(2))^2 < 430, so e^-mu is
  // a normal double.
  double pois = std::exp(-mu), term = 1.0, partial = 1.0, sum = 0.0;
  const double e_beta = std::exp(-beta);
  for (int j = 0; j < 4000; ++j) {
    if (j > 0) {
      pois *= mu / j;
      term *= beta / j;
      partial += term;
    }
    sum += pois * (1.0 - e_beta * partial);
    if (j > mu && pois < 1e-17) break;
  }
  return std::clamp(sum, 0.0, 1.0);
}

double CatchProbability::persistence(double seconds_left) const {
  if (!(seconds_left > 0.0)) return 1.0;
  if (!(settings_.follow_time > 0.0)) return 0.0;
  return std::exp(-seconds_left / settings_.follow_time);
}

double CatchProbability::terminal_sigma(double observation_noise, double extension, double reach_bound,
                                        double seconds_left) const {
  const double s = persistence(seconds_left);
  const double e = std::abs(extension);
  const double expected = s * e + (1.0 - s) * std::max(e, reach_bound);
  return std::max(settings_.miss_scale * std::abs(observation_noise) * expected, settings_.min_sigma);
}

double CatchProbability::operator()(const std::vector<Vec2>& particles, const Vec2& ee_T, double radius,
                                    double seconds_left, double sigma_T) const {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (particles.empty() || !ee_T.allFinite() || !std::isfinite(radius) || !std::isfinite(sigma_T) || radius < 0.0)
    return kNaN;
  const double s = persistence(seconds_left);
  const double sigma = std::sqrt(std::max(1.0 - s * s, 0.0)) * std::max(sigma_T, 0.0);
  double sum = 0.0;
  if (sigma <= 1e-9) {
    for (const Vec2& p : particles) {
      if (!p.allFinite()) return kNaN;
      sum += s * (p - ee_T).norm() <= radius ? 1.0 : 0.0;
    }
    return sum / static_cast<double>(particles.size());
  }
  // disc_probability depends on the particle through its offset alone: tabulate it once a tick over
  // [0, radius + 9 sigma] (zero beyond) and interpolate linearly, instead of a series per particle.
  // An entry is computed when a particle first needs it: the cloud covers a few of the 65 knots, and
  // the far knots' series are the longest (they run past the noncentrality).
  const double span = radius + 9.0 * sigma;
  // A spread so wide its table overflows: the chance of the disc, about radius^2 / (2 sigma^2), is 0.
  if (!std::isfinite(span)) return 0.0;
  const double h = span / kTable;
  std::array<double, kTable + 1> table;
  table.fill(kNaN);  // not computed yet (disc_probability of finite inputs is never NaN)
  const auto knot = [&](int k) {
    double& v = table[static_cast<std::size_t>(k)];
    if (std::isnan(v)) v = disc_probability(k * h, radius, sigma);
    return v;
  };
  for (const Vec2& p : particles) {
    if (!p.allFinite()) return kNaN;
    const double x = s * (p - ee_T).norm() / h;
    // Beyond the table, or no number at all (0 * an overflowed offset, an overflowed span): no
    // catch. A NaN index would be undefined behaviour (a crash the planning-API fuzzer's corpus
    // found).
    if (!(x < kTable)) continue;
    const int k = static_cast<int>(x);
    const double f = x - k;
    sum += (1.0 - f) * knot(k) + f * knot(k + 1);
  }
  return std::clamp(sum / static_cast<double>(particles.size()), 0.0, 1.0);
}

}  // namespace bc
