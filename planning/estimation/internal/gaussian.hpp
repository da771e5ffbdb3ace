#pragma once
// The standard normal's distribution and density, and the one moment the contact remedies need.
// Shared by the filter's map contacts (ekf.cpp) and its robot contacts (robot_contact.cpp).
#include <cmath>

namespace bc {

// P(X < x) for a standard normal X.
inline double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
inline double normal_pdf(double x) { return std::exp(-0.5 * x * x) * 0.3989422804014327; }  // 1/sqrt(2 pi)

// E[min(v, 0)^2] for v ~ N(mean, var): the second moment of an approach speed, in closed form,
// (mean^2 + var) Phi(-mean / sd) - mean sd phi(mean / sd); with var <= 0, that of v = mean.
inline double approach_second_moment(double mean, double var) {
  if (!(var > 0.0)) return mean < 0.0 ? mean * mean : 0.0;
  const double sd = std::sqrt(var);
  return (mean * mean + var) * normal_cdf(-mean / sd) - mean * sd * normal_pdf(mean / sd);
}

}  // namespace bc
