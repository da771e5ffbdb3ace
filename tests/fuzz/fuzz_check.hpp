#pragma once
// A failed property in a fuzz target: print it and abort, which libFuzzer reports as a crash and
// saves the input that caused it (crash-<sha1>) for a regression test.
#include <cstdio>
#include <cstdlib>
#include <string>

namespace bc::fuzz {

[[noreturn]] inline void fail(const char* what, const std::string& detail = std::string()) {
  std::fprintf(stderr, "fuzz property failed: %s%s%s\n", what, detail.empty() ? "" : ": ", detail.c_str());
  std::abort();
}

}  // namespace bc::fuzz

#define BC_FUZZ_CHECK(cond) \
  do {                      \
    if (!(cond)) ::bc::fuzz::fail(#cond); \
  } while (0)
