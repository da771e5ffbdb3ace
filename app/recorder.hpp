#pragma once
// The episode log (docs/recording-format.md): JSON Lines, one header line, one line per TickRecord
// (t = 0..k, the last one the final state with no control applied), one summary line. Doubles are
// written in their shortest round-trip form, so a replay reads back the exact bits the run drew
// from; non-finite numbers (a NaN observation, a diverged estimate) are written as null and read
// back as NaN.
#include <cstdint>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/sim/tick_record.hpp"
#include "engine/scene.hpp"

namespace bc {

// The version of the log format (the header's `format`); readers refuse others.
constexpr int kRecordingFormat = 1;

// The program version compiled in (BC_VERSION).
const char* program_version();

struct RecordingHeader {
  std::string version = program_version();  // of the program that wrote the log
  std::string command = "run";               // run | play | replay (a branch)
  Scene scene;                               // fully resolved; written as JSON and as YAML text
  std::string planner;                       // the planner at tick 0
  std::string planner_settings_json = "{}";  // the planner's settings as a JSON object
  std::uint64_t seed = 0;
  double phi_told = 0.0;                     // what the robot was told (constant for an episode)
  double phi_true = 0.0;
  bool particles = false;                    // whether tick lines carry `particles`
  // A what-if branch (`balloon replay LOG --from K`): the log it branched from, as given, and K.
  // Its lines before tick K are that log's, timing aside; from K on another planner or a script drives.
  std::optional<std::string> branch_log;
  int branch_tick = 0;
};

// A key `balloon play` took (docs/keys.md): one event line each, just before the tick line of the
// tick it applies at (`tick`; T for keys taken after the last tick ran).
struct KeyEvent {
  int tick = 0;
  std::string key;     // the key's name, e.g. `p`, `left`
  std::string action;  // what it did, e.g. `planner ekf`, `base +x`, `ignored: paused`
};

// One complete log read back.
struct Recording {
  RecordingHeader header;
  std::vector<TickRecord> records;  // ticks 0..k, consecutive; the last one is the final state
  EpisodeSummary summary;
  std::vector<std::string> events;  // `"type":"event"` lines, as their JSON text (play's keys)
  std::vector<KeyEvent> key_events; // the same lines, read
  std::vector<int> record_lines;    // the 1-based line of each record, for messages
};

// A malformed log: `FILE:LINE: field: what is wrong`. The reader throws nothing else.
struct LogError : std::runtime_error {
  LogError(const std::string& file_name, int line_number, const std::string& field_name,
           const std::string& problem_text);
  std::string file;
  int line = 0;         // 1-based; 0 when the problem is the file as a whole
  std::string field;    // the key, e.g. `balloon[2]`, `cov[1][3]`; `(json)`, `(file)`, `(line)`
  std::string problem;
};

// The scene as a JSON object mirroring the YAML schema (docs/scene-format.md).
std::string scene_to_json(const Scene& scene);

// The three kinds of line, without the newline.
std::string header_line(const RecordingHeader& header);
std::string tick_line(const TickRecord& r, bool particles);
std::string summary_line(const EpisodeSummary& s);
std::string event_line(const KeyEvent& e);
// The summary as a JSON object (the summary line without its "type").
std::string summary_json(const EpisodeSummary& s);

// Writes a log line by line to `path` (the caller's temporary name); every write is checked.
class LogWriter {
 public:
  // Opens `path` and writes the header; throws std::runtime_error if it cannot.
  LogWriter(const std::string& path, const RecordingHeader& header);
  void write(const TickRecord& r);
  void write_summary(const EpisodeSummary& s);
  void write_event(const KeyEvent& e);
  // Flushes and closes; throws std::runtime_error if any write failed (disk full, ...).
  void close();

 private:
  void put(const std::string& line);
  std::string path_;
  std::ofstream out_;
  bool particles_ = false;
};

// Parses a whole log. `source_name` names it in errors. Throws only LogError, whatever the bytes.
Recording parse_log(const std::string& text, const std::string& source_name);
// Reads and parses a log file (an unreadable file is a LogError at line 0).
Recording read_log(const std::string& path);

}  // namespace bc
