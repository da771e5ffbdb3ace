// The shortest round-trip formatter: every text reads back (through strtod, not the formatter's own
// library) to the same bits, and its length is the shortest the C++17 rule allows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "app/number_text.hpp"

namespace bc {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(NumberText, HardValuesReadBackToTheSameBits) {
  const double two53 = 9007199254740992.0;
  const std::vector<double> values = {
      0.1, 0.2, 0.1 + 0.2, 1.0 / 3.0, 2.0 / 3.0, 1e-300, 5e-324, 3 * 5e-324, -0.0, 0.0,
      two53, two53 + 2.0, two53 * 3.0 + 6.0, std::nextafter(1.0, 2.0), std::nextafter(1.0, 0.0),
      std::numeric_limits<double>::max(), std::numeric_limits<double>::min(),
      std::numeric_limits<double>::min() / 2.0,  // a denormal
      std::nextafter(std::numeric_limits<double>::min(), 0.0), 1e23, 8.41e21, 5.0e-310, -1.5e-7, 123456.789e3,
      6.02214076e23, 299792458.0, 1.0 / 7.0, -2.2250738585072014e-308};
  for (const double v : values) {
    const std::string text = shortest_text(v);
    char* end = nullptr;
    const double back = std::strtod(text.c_str(), &end);
    EXPECT_EQ(end, text.c_str() + text.size()) << text;
    EXPECT_TRUE(same_bits(back, v)) << text << " read back as " << back;
  }
}

TEST(NumberText, WritesTheShortestFormFixedOnATie) {
  const std::vector<std::pair<double, std::string>> cases = {
      {0.1, "0.1"},
      {0.3, "0.3"},
      {1.0, "1"},                    // no ".0", unlike nlohmann's JSON
      {100.0, "100"},
      {123456.0, "123456"},
      {-0.0, "-0"},                  // the sign of zero is kept
      {0.0, "0"},
      {0.1 + 0.2, "0.30000000000000004"},  // 17 digits: the nearest double to 0.3 is another one
      {1.0 / 3.0, "0.3333333333333333"},
      {9007199254740992.0, "9007199254740992"},       // 2^53
      {9007199254740994.0, "9007199254740994"},       // 2^53 + 2, the next double
      {1e15, "1e+15"},               // 5 characters against 16
      {1e21, "1e+21"},
      {1e-300, "1e-300"},
      {5e-324, "5e-324"},            // the smallest denormal: one digit suffices
      {0.001, "0.001"},              // "1e-03" is as long: the fixed form wins the tie
      {0.0001, "1e-04"},             // "0.0001" is longer; the exponent has at least two digits
      {1e-7, "1e-07"},
      {-1.5e-7, "-1.5e-07"},
      {1.7976931348623157e308, "1.7976931348623157e+308"},
      {2.2250738585072014e-308, "2.2250738585072014e-308"},
  };
  for (const auto& [v, text] : cases) EXPECT_EQ(shortest_text(v), text) << text;
}

TEST(NumberText, NonFiniteValuesAreSpelledAsToCharsDoes) {
  EXPECT_EQ(shortest_text(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(shortest_text(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(shortest_text(std::numeric_limits<double>::quiet_NaN()), "nan");
}

}  // namespace
}  // namespace bc
