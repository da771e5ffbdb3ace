#pragma once
// The key map of `balloon play` and the parser of its keyboard scripts (docs/keys.md). No OpenCV:
// the window turns its key codes into these names (app/window.hpp), and a script is a list of them.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "planning/model/robot_model.hpp"

namespace bc {

struct KeyInfo {
  const char* name;  // as written in a script: space, left, ..., a, 1
  const char* help;  // one line for docs/keys.md and `balloon play --help`
};

// Every key of the map, in the order of docs/keys.md.
const std::vector<KeyInfo>& key_map();
bool is_key_name(const std::string& name);
// "space, left, right, ..." for messages.
std::string key_names();
// The key map as aligned lines ("  space   pause / resume\n..."), for --help and play's help overlay.
std::string key_help();
// play's help overlay (`h`): a title line, then the lines of key_help().
std::vector<std::string> key_help_lines();

// The command of a motion key in manual mode: one axis at its limit, the others zero. Arrows: a
// holonomic base's x and y accelerations (+-max_base_accel); a differential base's forward
// acceleration (up / down, +-max_base_accel) and turning acceleration (left / right,
// +-max_turn_accel, left counterclockwise). a/d: joint 1, w/s: joint 2, +-max_joint_accel. Nothing
// for keys that do not move the robot.
std::optional<Eigen::Vector4d> motion_command(const std::string& key, const RobotParams& robot);
// What a motion key does, as the log's event says it: `base +x`, `forward -`, `turn +`, `joint2 -`
// (docs/keys.md); empty for keys that do not move the robot.
std::string motion_name(const std::string& key, Drive drive);

// The overlay a digit key toggles: 1 ring, 2 estimate, 3 goal, 4 particles, 5 plan, 6 hud (0: none).
int overlay_number(const std::string& key);
const char* overlay_name(int number);

// One entry of a script: `KEY`, `KEY xN` or `wait N`.
struct ScriptEntry {
  std::string key;  // a key name of the map; empty for `wait`
  int count = 1;    // N: presses (instant keys), ticks held (motion keys, n) or ticks waited
  int line = 0;     // 1-based position of the entry in its file
  int column = 0;
};

struct KeyScript {
  std::string source;  // the file name, for messages
  std::vector<ScriptEntry> entries;
};

constexpr int kMaxScriptCount = 10'000'000;  // the scene loader's limit on ticks

// A malformed script: `FILE:LINE:COL: what is wrong` (`FILE: what` for the file as a whole).
struct ScriptError : std::runtime_error {
  ScriptError(const std::string& file_name, int line_number, int column_number, const std::string& problem_text);
  std::string file;
  int line = 0;    // 1-based; 0 for the file as a whole
  int column = 0;  // 1-based byte column
  std::string problem;
};

// Parses script text; `source_name` names it in errors. Throws only ScriptError.
KeyScript parse_key_script(const std::string& text, const std::string& source_name);
// Reads and parses a script file (an unreadable file is a ScriptError at line 0).
KeyScript read_key_script(const std::string& path);

}  // namespace bc
