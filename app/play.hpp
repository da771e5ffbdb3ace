#pragma once
// `balloon play` (docs/keys.md): the episode loop of `run`, driven by the key map of app/keys.hpp,
// from a keyboard script (headless, at full speed, the same log bytes every time) and/or live in a
// window at real time (app/window.hpp). The function returns the exit code; app/cli.cpp only parses.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "app/frame_outputs.hpp"
#include "app/recorder.hpp"
#include "app/sim/tick_record.hpp"
#include "planning/planners/planner_settings.hpp"

namespace bc {

struct PlayOptions {
  std::string scene;               // scene file
  std::string planner = "ekf-pf";  // the planner at tick 0; `p` cycles through planner_names()
  std::uint64_t seed = 1;          // the first episode's seed; each `r` adds 1
  std::vector<SettingOverride> settings;  // --set: every planner's settings that differ from the defaults
  std::string keys;                // keyboard script; empty: none
  std::string log;                 // JSON Lines log of the last episode; empty: none
  bool particles = false;          // write the particles into the log
  bool window = false;             // show the frames at real time with the key map live
  bool quiet = false;              // no notes on the files written
  bool force = false;              // overwrite existing outputs
  // Video, PNG directory (also where snapshots go), frame size and the overlays at the start.
  RenderOptions render;
  // Sees each record after it is logged (t = 0..k, then the final state), for tests. The records a
  // step back (`b`) or a branch re-simulates are logged again but not shown to it: it sees the ticks
  // as they are played.
  std::function<void(const TickRecord&)> on_tick;
  // A what-if branch (`balloon replay LOG --from K`): the first episode is this log's, re-simulated
  // to tick `branch_tick` (its scene, seed and settings; `planner` takes over there), then the script
  // drives; null: a fresh episode.
  const Recording* branch = nullptr;
  std::string branch_log;  // the log's name as given, for messages and the new log's header
  int branch_tick = 0;
};

// The ticks the step-back key `b` goes back.
constexpr int kStepBackTicks = 10;

// `balloon play`: one summary line per episode on `out` (an episode left by `r` before T adds
// `restarted=true`); notes and errors on `err`. Bad input (scene, planner, script, no display for
// --window, outputs) is exit 2 before anything runs; SIGINT / SIGTERM stop at the end of the tick
// (exit 130); `q` and the end of the episode exit 0.
int play_command(const PlayOptions& options, std::ostream& out, std::ostream& err);

struct ReplayOptions;
// `balloon replay LOG --from K` (docs/commands.md): a play session whose first episode is the log's
// re-simulated to K, checked tick by tick (a difference is exit 2 naming the tick and the field,
// nothing written), with --planner and/or --keys taking over at K.
int branch_command(const ReplayOptions& options, std::ostream& out, std::ostream& err);

// Where the snapshots of `s` / `c` go: the --png directory, else the directory of the video, else
// that of the log, else the current directory.
std::string snapshot_dir(const PlayOptions& options);

// The snapshot name of a tick: DIR/snapshot-seed<S>-tick-0042.png; `-2`, `-3`, ... is appended
// before `.png` while that name exists (a snapshot never overwrites a file).
std::string snapshot_path(const std::string& dir, std::uint64_t seed, int tick);

}  // namespace bc
