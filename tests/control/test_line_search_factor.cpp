// The factor by which a rejected line-search step is shortened (IlqrSettings::line_search_interpolate):
// the minimiser of the parabola q(a) = J0 + dV1 a + c a^2 through J(alpha), as a fraction of alpha,
// kept within [0.1, 0.5]. The expected values are worked by hand from that formula.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "planning/control/ilqr.hpp"

namespace bc {
namespace {

TEST(LineSearchFactor, HalvingWhenInterpolationIsOff) {
  EXPECT_EQ(line_search_factor(false, 10.0, 20.0, 1.0, -4.0), 0.5);
  EXPECT_EQ(line_search_factor(false, 10.0, std::numeric_limits<double>::infinity(), 0.25, -4.0), 0.5);
}

TEST(LineSearchFactor, TheParabolasMinimiserWithinATenthAndAHalfOfAlpha) {
  // J0 = 10, slope -4, J(1) = 20: c = (20 - 10 + 4) / 1 = 14, minimiser 4 / 28 = 1/7.
  EXPECT_NEAR(line_search_factor(true, 10.0, 20.0, 1.0, -4.0), 1.0 / 7.0, 1e-15);
  // alpha = 0.5, J(0.5) = 10: c = (10 - 10 + 2) / 0.25 = 8, minimiser 4 / 16 = 0.25 = 0.5 alpha.
  EXPECT_NEAR(line_search_factor(true, 10.0, 10.0, 0.5, -4.0), 0.5, 1e-15);
  // J(1) = 11: c = 5, minimiser 0.4.
  EXPECT_NEAR(line_search_factor(true, 10.0, 11.0, 1.0, -4.0), 0.4, 1e-15);
  // Far overshoot, J(1) = 100: c = 94, minimiser 4 / 188 = 0.021, kept at 0.1.
  EXPECT_EQ(line_search_factor(true, 10.0, 100.0, 1.0, -4.0), 0.1);
  // Barely rejected, J(1) = 6.1 (the model promised 6): c = 0.1, minimiser 20, kept at 0.5.
  EXPECT_EQ(line_search_factor(true, 10.0, 6.1, 1.0, -4.0), 0.5);
}

TEST(LineSearchFactor, NoUsableParabolaFallsBackSafely) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // A rollout that diverged: the shortest step.
  EXPECT_EQ(line_search_factor(true, 10.0, inf, 1.0, -4.0), 0.1);
  EXPECT_EQ(line_search_factor(true, 10.0, nan, 1.0, -4.0), 0.1);
  // No descent direction according to the model: the shortest step.
  EXPECT_EQ(line_search_factor(true, 10.0, 20.0, 1.0, 0.0), 0.1);
  // A concave fit (J(alpha) below the tangent): halving.
  EXPECT_EQ(line_search_factor(true, 10.0, 5.0, 1.0, -4.0), 0.5);
}

}  // namespace
}  // namespace bc
