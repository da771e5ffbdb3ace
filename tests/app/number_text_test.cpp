// The app's one number form (app/io/number_text.hpp) and its JSON writer (app/io/json_writer.hpp):
// every text reads back (through strtod, not the formatter's own library) to the same bits; the
// layout is the hand-worked one of the header's rule; and it is nlohmann-json's, checked against
// nlohmann's own serializer, wherever nlohmann's digits are the shortest (its Grisu2 now and then
// writes a digit more, or another 16- or 17-digit text that reads back to the same double).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/io/json_writer.hpp"
#include "app/io/number_text.hpp"

namespace bc {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The significant digits of a number's text: "1.2300e+05" and "123000.0" both have "123".
std::string significant_digits(const std::string& text) {
  std::string d;
  for (const char c : text) {
    if (c == 'e') break;
    if (c >= '0' && c <= '9') d += c;
  }
  const auto a = d.find_first_not_of('0');
  if (a == std::string::npos) return "0";
  const auto b = d.find_last_not_of('0');
  return d.substr(a, b - a + 1);
}

TEST(NumberText, HardValuesReadBackToTheSameBits) {
  const double two53 = 9007199254740992.0;
  const std::vector<double> values = {
      0.1, 0.2, 0.1 + 0.2, 1.0 / 3.0, 2.0 / 3.0, 1e-300, 5e-324, 3 * 5e-324, -0.0, 0.0,
      two53, two53 + 2.0, two53 * 3.0 + 6.0, std::nextafter(1.0, 2.0), std::nextafter(1.0, 0.0),
      std::numeric_limits<double>::max(), std::numeric_limits<double>::min(),
      std::numeric_limits<double>::min() / 2.0,  // a denormal
      std::nextafter(std::numeric_limits<double>::min(), 0.0), 1e23, 8.41e21, 5.0e-310, -1.5e-7, 123456.789e3,
      6.02214076e23, 299792458.0, 1.0 / 7.0, -2.2250738585072014e-308, 1e15, 1e16, 999999999999999.9};
  for (const double v : values) {
    const std::string text = number_text(v);
    char* end = nullptr;
    const double back = std::strtod(text.c_str(), &end);
    EXPECT_EQ(end, text.c_str() + text.size()) << text;
    EXPECT_TRUE(same_bits(back, v)) << text << " read back as " << back;
  }
}

TEST(NumberText, LaysOutTheShortestDigitsByTheJsonRule) {
  const std::vector<std::pair<double, std::string>> cases = {
      {0.1, "0.1"},
      {0.3, "0.3"},
      {1.0, "1.0"},                  // a whole number stays visibly a double
      {100.0, "100.0"},
      {123456.0, "123456.0"},
      {-0.0, "-0.0"},                // the sign of zero is kept
      {0.0, "0.0"},
      {-2.5, "-2.5"},
      {0.1 + 0.2, "0.30000000000000004"},  // 17 digits: the nearest double to 0.3 is another one
      {1.0 / 3.0, "0.3333333333333333"},
      {123456789012345.0, "123456789012345.0"},       // the point 15 digits in: still fixed
      {999999999999999.9, "999999999999999.9"},
      {1e15, "1e+15"},                                // the point 16 digits in: scientific
      {9007199254740992.0, "9.007199254740992e+15"},  // 2^53
      {1e21, "1e+21"},
      {1e-300, "1e-300"},
      {5e-324, "5e-324"},            // the smallest denormal: one digit suffices
      {0.001, "0.001"},
      {0.0001, "0.0001"},            // four zeros after the point: still fixed
      {0.00012, "0.00012"},
      {1e-5, "1e-05"},               // five: scientific, the exponent with two digits
      {-1.5e-7, "-1.5e-07"},
      {1.7976931348623157e308, "1.7976931348623157e+308"},
      {2.2250738585072014e-308, "2.2250738585072014e-308"},
  };
  for (const auto& [v, text] : cases) EXPECT_EQ(number_text(v), text) << text;
}

TEST(NumberText, NonFiniteValuesHaveAWordEachAndTheWriterNullsThem) {
  EXPECT_EQ(number_text(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(number_text(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(number_text(std::numeric_limits<double>::quiet_NaN()), "nan");
  const nlohmann::ordered_json j = {{"a", std::numeric_limits<double>::quiet_NaN()},
                                    {"b", -std::numeric_limits<double>::infinity()}};
  EXPECT_EQ(json_text(j), R"({"a":null,"b":null})");
}

// Random doubles of every magnitude (random bit patterns) and of the magnitudes the app writes
// (uniform in [-1e4, 1e4], a few decimals): the same text as nlohmann's dump, except where nlohmann
// writes more significant digits than needed or, at 16 or 17 digits, another of the decimals that
// read back; ours is then never the longer, and both read back.
TEST(NumberText, AgreesWithNlohmannWhereverItsDigitsAreTheShortest) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> app_range(-1e4, 1e4);
  int differ = 0, total = 0;
  for (int i = 0; i < 200000; ++i) {
    double v;
    if (i % 2 == 0) {
      const std::uint64_t bits = rng();
      std::memcpy(&v, &bits, sizeof v);
      if (!std::isfinite(v)) continue;
    } else {
      v = app_range(rng);
      if (i % 4 == 1) v = std::round(v * 1000.0) / 1000.0;
    }
    ++total;
    const std::string ours = number_text(v);
    const std::string theirs = nlohmann::json(v).dump();
    if (ours == theirs) continue;
    ++differ;
    const std::size_t a = significant_digits(ours).size(), b = significant_digits(theirs).size();
    EXPECT_LE(a, b) << ours << " vs " << theirs;
    // Two texts of the same length that both read back: only with 16 or 17 digits, where the
    // double's rounding interval can hold two decimals that differ in the last digit.
    if (a == b) {
      EXPECT_GE(a, 16u) << ours << " vs " << theirs;
      EXPECT_EQ(significant_digits(ours).substr(0, a - 1), significant_digits(theirs).substr(0, a - 1)) << ours;
    }
    EXPECT_TRUE(same_bits(std::strtod(ours.c_str(), nullptr), v)) << ours;
    EXPECT_TRUE(same_bits(std::strtod(theirs.c_str(), nullptr), v)) << theirs;
  }
  EXPECT_GT(total, 190000);
  EXPECT_LT(differ, total / 50) << differ << " of " << total << " differ";
}

// The document layout is nlohmann's dump, compact and indented, for any document whose doubles
// nlohmann writes shortest (here: short decimals), with strings escaped and bad UTF-8 replaced.
TEST(JsonText, LaysOutDocumentsAsNlohmannsDumpDoes) {
  nlohmann::ordered_json j;
  j["name"] = "tab\there \"quoted\" \xC3\xA9";
  j["n"] = 42;
  j["u"] = std::uint64_t{18446744073709551615u};
  j["neg"] = -7;
  j["x"] = 0.25;
  j["whole"] = 3.0;
  j["flag"] = true;
  j["none"] = nullptr;
  j["empty_object"] = nlohmann::ordered_json::object();
  j["empty_array"] = nlohmann::ordered_json::array();
  j["nested"] = {{"list", {1.5, -2.0, {{"deep", "x"}}}}, {"z", 1e-7}};
  for (const int indent : {-1, 0, 1, 2, 4}) {
    EXPECT_EQ(json_text(j, indent), j.dump(indent)) << indent;
  }
  const nlohmann::json bad = std::string("ok \xFF end");
  EXPECT_EQ(json_text(bad), bad.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

}  // namespace
}  // namespace bc
