#pragma once
// Text for the one-line messages of the commands and readers. Header-only: the fuzz targets compile
// the readers without the rest of the app.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace bc {

// A message (an exception's what(), say) on one line: line breaks become spaces.
inline std::string one_line(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

// One number through a printf format: fmt("%.3f", 0.1234) is "0.123".
inline std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// A number as a printed report shows it: through the format, or "-" when it is not finite (a rate
// over no episodes, say).
inline std::string cell(const char* f, double v) { return std::isfinite(v) ? fmt(f, v) : "-"; }

// The items with `sep` between them: "naive, ekf, ekf-pf, oracle".
inline std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

// User input quoted in a message (key scripts, logs): printable ASCII as it is, every other byte as
// \xNN, cut after `max` characters. (The scene loader keeps UTF-8 text whole:
// engine/scene_loader.cpp.)
inline std::string printable(const std::string& s, std::size_t max = 40) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (out.size() >= max) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(c));
      out += buf;
    }
  }
  return out;
}

// The lines of a text in turn, numbered from 1: a last line without a '\n' counts, and the '\r' of a
// "\r\n" is dropped.
class Lines {
 public:
  explicit Lines(const std::string& text) : text_(text) {}
  // The next line into `line`; false at the end.
  bool next(std::string& line) {
    if (pos_ >= text_.size()) return false;
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    line.assign(text_, pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }
  // The number of the line `next` gave last.
  int number() const { return number_; }

 private:
  const std::string& text_;
  std::size_t pos_ = 0;
  int number_ = 0;
};

}  // namespace bc
