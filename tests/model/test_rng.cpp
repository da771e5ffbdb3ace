// Seeded streams: reproducible, independent per purpose, and with the right moments.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "planning/model/rng.hpp"

namespace bc {
namespace {

TEST(Rng, SameSeedAndStreamGiveTheSameSequence) {
  Rng a(42, Stream::kObservation), b(42, Stream::kObservation);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next(), b.next());
}

TEST(Rng, StreamsOfOneSeedDiffer) {
  Rng a(42, Stream::kObservation), b(42, Stream::kTurbulence);
  int equal = 0;
  for (int i = 0; i < 1000; ++i) equal += a.next() == b.next();
  EXPECT_EQ(equal, 0);
}

TEST(Rng, DrawZeroIsTheStreamItselfAndEveryOtherDrawIsAnotherSequence) {
  Rng a(42, Stream::kTurbulence), b(42, Stream::kTurbulence, 0);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next(), b.next());
  // The first output of every (stream, draw) pair of small numbers, and of the plain seeds near 42:
  // no two alike (a collision would make two "independent" futures, or a future and a stream, one).
  std::vector<std::uint64_t> first;
  for (std::uint64_t s = 1; s <= 6; ++s)
    for (std::uint64_t d = 0; d <= 16; ++d) first.push_back(Rng(42, static_cast<Stream>(s), d).next());
  for (std::uint64_t seed = 30; seed <= 54; ++seed) first.push_back(Rng(seed).next());
  std::sort(first.begin(), first.end());
  EXPECT_EQ(std::adjacent_find(first.begin(), first.end()), first.end());
}

TEST(Rng, NormalHasZeroMeanAndUnitVariance) {
  Rng r(3);
  const int n = 200000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s += x;
    s2 += x * x;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  // Standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for the variance.
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(var, 1.0, 0.015);
}

TEST(Rng, UniformStaysInItsInterval) {
  Rng r(5);
  double lo = 1, hi = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = r.uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_LT(lo, 1e-3);
  EXPECT_GT(hi, 1 - 1e-3);
}

}  // namespace
}  // namespace bc
