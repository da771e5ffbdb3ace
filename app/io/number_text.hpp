#pragma once
// The one text form of a double in every file the app writes for programs to read: the episode log,
// the eval JSON (through app/io/json_writer.hpp) and the eval CSV. The digits are the shortest that
// read back to the same bits (C++17 std::to_chars, Ryu); they are laid out as JSON writers commonly
// do, nlohmann-json's rule, so that a whole number stays visibly a double:
//   - fixed while the decimal point falls within 15 digits of the first one, or within 4 zeros
//     after it: 1.0, 123456.0, 0.1, 0.001, 0.0001, -0.0;
//   - otherwise scientific, with a sign and at least two digits in the exponent: 1e+15,
//     9.007199254740992e+15, 1e-05, 5e-324.
// Non-finite values have no JSON form; callers write null (JSON) or an empty cell (CSV) for them,
// and number_text spells them "nan", "inf", "-inf" only so that it has no undefined input.
// Header-only, like app/io/text.hpp: the recorder's fuzz target compiles the log's code alone.
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace bc {

inline std::string number_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::string out = std::signbit(v) ? "-" : "";
  if (v == 0.0) return out + "0.0";
  // "d.ddde±XX": the shortest digits and the exponent of the first one.
  char buf[32];  // the longest, "-2.2250738585072014e-308", is 24 characters
  const auto r = std::to_chars(buf, buf + sizeof buf, std::fabs(v), std::chars_format::scientific);
  const std::string sci(buf, r.ptr);
  const std::size_t e = sci.find('e');
  std::string digits = sci.substr(0, e);
  if (digits.size() > 1) digits.erase(1, 1);  // drop the point
  const int k = static_cast<int>(digits.size());
  const int n = std::atoi(sci.c_str() + e + 1) + 1;  // the point's place, counted from the first digit
  if (k <= n && n <= 15) return out + digits + std::string(static_cast<std::size_t>(n - k), '0') + ".0";
  if (0 < n && n <= 15) return out + digits.substr(0, static_cast<std::size_t>(n)) + "." + digits.substr(static_cast<std::size_t>(n));
  if (-4 < n && n <= 0) return out + "0." + std::string(static_cast<std::size_t>(-n), '0') + digits;
  out += digits.substr(0, 1);
  if (k > 1) out += "." + digits.substr(1);
  const int x = n - 1;
  out += x < 0 ? "e-" : "e+";
  const int ax = std::abs(x);
  if (ax < 10) out += '0';
  return out + std::to_string(ax);
}

}  // namespace bc
