#pragma once
// A double as the shortest decimal text that reads back to the same bits (C++17 std::to_chars):
// 0.1 is "0.1", 1.0 is "1", 1e21 is "1e+21", -0.0 is "-0", the smallest denormal "5e-324". Of the
// fixed and the scientific form the shorter is taken, the fixed one on a tie. Non-finite values come
// out as to_chars spells them ("inf", "-inf", "nan"); a format with its own rule for them (the eval
// CSV's empty cell) applies it before calling.
//
// The app's JSON documents (the episode log, the eval JSON) get their digits from nlohmann's
// serializer instead, which also round-trips but spells whole numbers "1.0": their bytes are theirs.
// Header-only, like app/text.hpp: bc_eval uses it without linking bc_app.
#include <charconv>
#include <string>

namespace bc {

inline std::string shortest_text(double v) {
  char buf[32];  // the longest output, "-2.2250738585072014e-308", is 24 characters
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace bc
