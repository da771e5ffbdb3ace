// libFuzzer target: the episode-log reader that replay uses (app/recorder.hpp) on arbitrary bytes.
// Checks, beyond "no crash, no leak, no undefined behaviour" (ASan + UBSan):
// - parse_log throws nothing but LogError, whose message is one line naming the source;
// - an accepted log written back line by line (header_line, event_line, tick_line, summary_line)
//   parses again and writes back to the same bytes: the writer and the reader agree.
#include <cstddef>
#include <cstdint>
#include <string>

#include "app/recorder.hpp"
#include "fuzz_check.hpp"

namespace {

std::string write_back(const bc::Recording& rec) {
  std::string out = bc::header_line(rec.header) + "\n";
  std::size_t e = 0;
  for (std::size_t i = 0; i < rec.records.size(); ++i) {
    for (; e < rec.key_events.size() && rec.key_events[e].tick == static_cast<int>(i); ++e) {
      out += bc::event_line(rec.key_events[e]) + "\n";
    }
    out += bc::tick_line(rec.records[i], rec.header.particles) + "\n";
  }
  for (; e < rec.key_events.size(); ++e) out += bc::event_line(rec.key_events[e]) + "\n";
  out += bc::summary_line(rec.summary) + "\n";
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  bc::Recording rec;
  try {
    rec = bc::parse_log(text, "fuzz.jsonl");
  } catch (const bc::LogError& e) {
    const std::string what = e.what();
    BC_FUZZ_CHECK(what.rfind("fuzz.jsonl", 0) == 0);
    BC_FUZZ_CHECK(what.find('\n') == std::string::npos);
    BC_FUZZ_CHECK(e.line >= 0);
    return 0;
  }
  BC_FUZZ_CHECK(!rec.records.empty());
  BC_FUZZ_CHECK(rec.summary.ticks == rec.records.back().tick);
  const std::string once = write_back(rec);
  bc::Recording again;
  try {
    again = bc::parse_log(once, "roundtrip.jsonl");
  } catch (const bc::LogError& e) {
    bc::fuzz::fail("the writer wrote a log the reader refuses", e.what());
  }
  BC_FUZZ_CHECK(write_back(again) == once);
  return 0;
}
