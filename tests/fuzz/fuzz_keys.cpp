// libFuzzer target: the key-script parser of `balloon play` (app/keys.hpp) on arbitrary bytes.
// Checks, beyond "no crash, no leak, no undefined behaviour" (ASan + UBSan):
// - parse_key_script throws nothing but ScriptError, whose message is one line naming the source;
// - every accepted entry is a key of the map (or a wait) with a count in 1..kMaxScriptCount and a
//   position inside the text.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "app/keys.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  bc::KeyScript script;
  try {
    script = bc::parse_key_script(text, "fuzz.keys");
  } catch (const bc::ScriptError& e) {
    const std::string what = e.what();
    BC_FUZZ_CHECK(what.rfind("fuzz.keys", 0) == 0);
    BC_FUZZ_CHECK(what.find('\n') == std::string::npos);
    BC_FUZZ_CHECK(e.line >= 0 && e.column >= 0);
    return 0;
  }
  const int lines = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  int last_line = 0;
  for (const bc::ScriptEntry& e : script.entries) {
    BC_FUZZ_CHECK(e.key.empty() || bc::is_key_name(e.key));
    BC_FUZZ_CHECK(e.count >= 1 && e.count <= bc::kMaxScriptCount);
    BC_FUZZ_CHECK(e.line >= 1 && e.line <= lines && e.line >= last_line);
    BC_FUZZ_CHECK(e.column >= 1 && static_cast<std::size_t>(e.column) <= text.size());
    last_line = e.line;
  }
  return 0;
}
