#pragma once
// The logic of the `balloon` subcommands as functions returning the exit code, so that tests call
// them without spawning a process; app/cli.cpp only parses options into these structs
// (docs/commands.md).
#include <atomic>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "app/frame_outputs.hpp"
#include "app/sim/tick_record.hpp"
#include "planning/planners/planner_settings.hpp"

namespace bc {

// Exit codes of every subcommand.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;      // a runtime failure (the encoder, a full disk, ...)
constexpr int kExitBadInput = 2;     // bad scene, planner, options, output path or log
constexpr int kExitInterrupted = 130;

// Set by the SIGINT / SIGTERM handler that run and replay install; the loop stops at the end of the
// tick it is in. Tests raise it directly, or raise(SIGINT).
std::atomic<bool>& interrupt_flag();

// Installs the SIGINT / SIGTERM handler (clearing the flag) for its lifetime, then restores the
// previous handlers. A second signal gets the default action (the process ends at once).
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct Saved;
  Saved* saved_;
};

struct RunOptions {
  std::string scene;                // scene file
  std::string planner = "ekf-pf";   // a name of planner_names()
  std::uint64_t seed = 1;
  std::vector<SettingOverride> settings;  // --set: the planner's settings that differ from the defaults
  std::string log;                  // JSON Lines log; empty: none
  bool particles = false;           // write the particles into the log
  bool quiet = false;               // no progress or render-speed lines
  bool json = false;                // the summary as one JSON object on stdout
  bool force = false;               // overwrite existing outputs
  RenderOptions render;
  bool measure_time = true;         // wall-clock tick_ms (off: 0, for byte-identical logs)
  // Sees each record after it is logged and rendered (tests raise the interrupt from here).
  std::function<void(const TickRecord&)> on_tick;
};

struct ReplayOptions {
  std::string log;                  // the log to render
  bool quiet = false;
  bool force = false;
  RenderOptions render;
  // A what-if branch (--from K): the episode re-simulated to tick K, then `planner` (empty: the one
  // running at K) and/or the key script `keys` go on from there; `branch_log` is the new log.
  std::optional<int> from;
  std::string planner;
  std::string keys;
  std::string branch_log;
};

// `balloon scene check FILE`: one OK line on `out`, or the loader's one-line error on `err` (exit 2).
int scene_check_command(const std::string& path, std::ostream& out, std::ostream& err);
// `balloon run`: the summary line (or JSON) on `out`; notes and errors on `err`.
int run_command(const RunOptions& options, std::ostream& out, std::ostream& err);
// `balloon replay`: re-renders a log; the log's summary line on `out`.
int replay_command(const ReplayOptions& options, std::ostream& out, std::ostream& err);

// The run summary as one line of key=value pairs (without a newline).
std::string summary_text(const EpisodeSummary& s, const std::string& codec);

}  // namespace bc
