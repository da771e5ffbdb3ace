#include "app/keys.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/io/text.hpp"

namespace bc {
namespace {

struct Token {
  std::string text;
  int column = 0;  // 1-based
};

std::vector<Token> tokens(const std::string& line) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < line.size()) {
    if (line[i] == ' ' || line[i] == '\t') {
      ++i;
      continue;
    }
    if (line[i] == '#') break;  // a comment runs to the end of the line
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '#') ++i;
    out.push_back({line.substr(start, i - start), static_cast<int>(start) + 1});
  }
  return out;
}

// A count of 1..kMaxScriptCount in plain decimal digits, or nothing.
std::optional<int> count_value(const std::string& digits) {
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) {
    return std::nullopt;
  }
  const long v = std::stol(digits);
  if (v < 1 || v > kMaxScriptCount) return std::nullopt;
  return static_cast<int>(v);
}

[[noreturn]] void fail_at(const std::string& source, int line, int column, const std::string& problem) {
  throw ScriptError(source, line, column, problem);
}

const std::string kCountRange = "a whole number from 1 to " + std::to_string(kMaxScriptCount);

}  // namespace

const std::vector<KeyInfo>& key_map() {
  static const std::vector<KeyInfo> keys = {
      {"space", "pause / resume"},
      {"n", "step one tick while paused"},
      {"p", "next planner: naive -> ekf -> ekf-pf -> oracle -> naive"},
      {"m", "manual mode on / off"},
      {"left", "manual: base x acceleration -max_base_accel (differential: turn +max_turn_accel) for one tick"},
      {"right", "manual: base x acceleration +max_base_accel (differential: turn -max_turn_accel) for one tick"},
      {"up", "manual: base y acceleration +max_base_accel (differential: forward) for one tick"},
      {"down", "manual: base y acceleration -max_base_accel (differential: backward) for one tick"},
      {"a", "manual: joint 1 acceleration +max_joint_accel (counterclockwise) for one tick"},
      {"d", "manual: joint 1 acceleration -max_joint_accel (clockwise) for one tick"},
      {"w", "manual: joint 2 acceleration +max_joint_accel (counterclockwise) for one tick"},
      {"s", "manual: joint 2 acceleration -max_joint_accel (clockwise) for one tick; auto: save a snapshot"},
      {"1", "overlay: observation ring on / off"},
      {"2", "overlay: estimate on / off"},
      {"3", "overlay: goal on / off"},
      {"4", "overlay: particles on / off"},
      {"5", "overlay: plan on / off"},
      {"6", "overlay: HUD on / off"},
      {"b", "back 10 ticks: the episode re-simulated from its start to there, then go on (what if...?)"},
      {"r", "restart with the next seed"},
      {"c", "save a PNG snapshot (in any mode)"},
      {"h", "help: this list over the window on / off"},
      {"q", "quit"},
  };
  return keys;
}

bool is_key_name(const std::string& name) {
  for (const KeyInfo& k : key_map()) {
    if (name == k.name) return true;
  }
  return false;
}

std::string key_names() {
  std::string out;
  for (const KeyInfo& k : key_map()) out += (out.empty() ? "" : ", ") + std::string(k.name);
  return out;
}

std::string key_help() {
  std::string out;
  for (const KeyInfo& k : key_map()) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "  %-6s %s\n", k.name, k.help);
    out += buf;
  }
  return out;
}

std::vector<std::string> key_help_lines() {
  std::vector<std::string> lines{"keys (h: hide this help)"};
  const std::string help = key_help();
  Lines text(help);
  for (std::string l; text.next(l);) lines.push_back(l);
  return lines;
}

std::optional<Eigen::Vector4d> motion_command(const std::string& key, const RobotParams& robot) {
  const double b = robot.max_base_accel, j = robot.max_joint_accel;
  if (robot.drive == Drive::kDifferential) {
    // u = [a, alpha, ddtheta1, ddtheta2]: up / down drive along the heading, left / right turn.
    const double w = robot.max_turn_accel;
    if (key == "up") return Eigen::Vector4d(b, 0, 0, 0);
    if (key == "down") return Eigen::Vector4d(-b, 0, 0, 0);
    if (key == "left") return Eigen::Vector4d(0, w, 0, 0);
    if (key == "right") return Eigen::Vector4d(0, -w, 0, 0);
  }
  if (key == "left") return Eigen::Vector4d(-b, 0, 0, 0);
  if (key == "right") return Eigen::Vector4d(b, 0, 0, 0);
  if (key == "up") return Eigen::Vector4d(0, b, 0, 0);
  if (key == "down") return Eigen::Vector4d(0, -b, 0, 0);
  if (key == "a") return Eigen::Vector4d(0, 0, j, 0);
  if (key == "d") return Eigen::Vector4d(0, 0, -j, 0);
  if (key == "w") return Eigen::Vector4d(0, 0, 0, j);
  if (key == "s") return Eigen::Vector4d(0, 0, 0, -j);
  return std::nullopt;
}

std::string motion_name(const std::string& key, Drive drive) {
  if (drive == Drive::kDifferential) {
    if (key == "up") return "forward +";
    if (key == "down") return "forward -";
    if (key == "left") return "turn +";
    if (key == "right") return "turn -";
  }
  if (key == "left") return "base -x";
  if (key == "right") return "base +x";
  if (key == "up") return "base +y";
  if (key == "down") return "base -y";
  if (key == "a") return "joint1 +";
  if (key == "d") return "joint1 -";
  if (key == "w") return "joint2 +";
  if (key == "s") return "joint2 -";
  return "";
}

int overlay_number(const std::string& key) {
  if (key.size() == 1 && key[0] >= '1' && key[0] <= '6') return key[0] - '0';
  return 0;
}

const char* overlay_name(int number) {
  static const char* names[] = {"", "ring", "estimate", "goal", "particles", "plan", "hud"};
  return number >= 1 && number <= 6 ? names[number] : "";
}

ScriptError::ScriptError(const std::string& file_name, int line_number, int column_number,
                         const std::string& problem_text)
    : std::runtime_error(file_name +
                         (line_number > 0 ? ":" + std::to_string(line_number) + ":" + std::to_string(column_number)
                                          : std::string()) +
                         ": " + problem_text),
      file(file_name),
      line(line_number),
      column(column_number),
      problem(problem_text) {}

KeyScript parse_key_script(const std::string& text, const std::string& source) {
  KeyScript script;
  script.source = source;
  Lines lines(text);
  std::string line;
  while (lines.next(line)) {
    const int line_no = lines.number();
    const std::vector<Token> t = tokens(line);
    if (t.empty()) continue;
    auto fail = [&](int column, const std::string& problem) { fail_at(source, line_no, column, problem); };
    ScriptEntry e;
    e.line = line_no;
    e.column = t[0].column;
    if (t[0].text == "wait") {
      if (t.size() < 2) {
        fail(t[0].column + 4, "wait needs a tick count: `wait N`, N " + kCountRange);
      }
      const auto n = count_value(t[1].text);
      if (!n) fail(t[1].column, "malformed count '" + printable(t[1].text) + "' (expected `wait N`, N " + kCountRange + ")");
      e.count = n.value_or(1);
    } else {
      if (!is_key_name(t[0].text)) {
        std::string lower = t[0].text;
        for (char& c : lower) {
          if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
        }
        const std::string hint = lower != t[0].text && is_key_name(lower)
                                     ? " (key names are lower case: '" + lower + "')"
                                     : " (expected one of: " + key_names() + ", or wait N)";
        fail(t[0].column, "unknown key '" + printable(t[0].text) + "'" + hint);
      }
      e.key = t[0].text;
      if (t.size() >= 2) {
        const std::string& c = t[1].text;
        const auto n = c.size() >= 2 && c[0] == 'x' ? count_value(c.substr(1)) : std::nullopt;
        if (!n) fail(t[1].column, "malformed count '" + printable(c) + "' (expected `" + e.key + " xN`, N " + kCountRange + ")");
        e.count = n.value_or(1);
      }
    }
    if (t.size() > 2) fail(t[2].column, "unexpected '" + printable(t[2].text) + "' after the entry (one entry a line)");
    script.entries.push_back(e);
  }
  return script;
}

KeyScript read_key_script(const std::string& path) {
  // A directory opens as a stream that reads nothing: it would pass for an empty script.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ScriptError(path, 0, 0, "is a directory (expected a key script)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScriptError(path, 0, 0, "cannot open for reading");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw ScriptError(path, 0, 0, "read failed");
  return parse_key_script(buf.str(), path);
}

}  // namespace bc
