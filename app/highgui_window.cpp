#include "app/highgui_window.hpp"

#include <algorithm>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace bc {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kScale = 0.42;
constexpr int kMargin = 12;   // px, from the frame's edges to the box and from the box to the text
constexpr int kLineGap = 6;   // px between lines

int text_width(const std::string& s) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, kScale, 1, &baseline).width;
}

// `text` cut at spaces into rows of at most `width` px (a single word wider than that runs over).
std::vector<std::string> wrap(const std::string& text, int width) {
  std::vector<std::string> out;
  std::string row;
  std::istringstream words(text);
  for (std::string w; words >> w;) {
    if (!row.empty() && text_width(row + " " + w) > width) {
      out.push_back(row);
      row = w;
    } else {
      row += (row.empty() ? "" : " ") + w;
    }
  }
  out.push_back(row);
  return out;
}

// One row of the box: a key's name and (a part of) its text, or a line of its own (name empty).
struct Row {
  std::string name, text;
};

}  // namespace

cv::Rect draw_help(cv::Mat& frame, const std::vector<std::string>& lines) {
  // A line "  NAME  TEXT" (app/keys.hpp, key_help) is drawn in two columns, since the font is not
  // monospaced; any other line as it is.
  std::vector<std::pair<std::string, std::string>> entries;
  int name_width = 0;
  for (const std::string& l : lines) {
    std::istringstream in(l);
    std::string name, text;
    if (l.rfind("  ", 0) == 0 && in >> name) {
      std::getline(in >> std::ws, text);
      name_width = std::max(name_width, text_width(name));
    } else {
      text = l;
    }
    entries.emplace_back(l.rfind("  ", 0) == 0 ? name : std::string(), text);
  }
  const int column = name_width + 2 * kMargin;  // where a key's text begins, from the text's left edge
  std::vector<Row> rows;
  int width = 0;
  for (const auto& [name, text] : entries) {
    if (name.empty()) {
      rows.push_back({"", text});
      width = std::max(width, text_width(text));
      continue;
    }
    const std::vector<std::string> parts = wrap(text, frame.cols - 4 * kMargin - column);
    for (std::size_t i = 0; i < parts.size(); ++i) {
      rows.push_back({i == 0 ? name : std::string(" "), parts[i]});
      width = std::max(width, column + text_width(parts[i]));
    }
  }
  int baseline = 0;
  const int line_height = cv::getTextSize("Ag", kFont, kScale, 1, &baseline).height + baseline + kLineGap;
  const cv::Rect box =
      cv::Rect(kMargin, kMargin, width + 2 * kMargin, static_cast<int>(rows.size()) * line_height + 2 * kMargin) &
      cv::Rect(0, 0, frame.cols, frame.rows);
  // A quarter of the frame shows through: the game stays visible behind the keys.
  cv::Mat roi = frame(box);
  roi.convertTo(roi, -1, 0.25, 0.0);
  const cv::Scalar white(255, 255, 255), yellow(80, 220, 255);
  int y = box.y + kMargin;
  for (const Row& r : rows) {
    y += line_height;
    const int text_y = y - baseline - kLineGap / 2;
    if (r.name.empty()) {
      cv::putText(frame, r.text, {box.x + kMargin, text_y}, kFont, kScale, white, 1, cv::LINE_AA);
      continue;
    }
    if (r.name != " ") cv::putText(frame, r.name, {box.x + kMargin, text_y}, kFont, kScale, yellow, 1, cv::LINE_AA);
    cv::putText(frame, r.text, {box.x + kMargin + column, text_y}, kFont, kScale, white, 1, cv::LINE_AA);
  }
  return box;
}

HighguiWindow::HighguiWindow(std::string title) : title_(std::move(title)) {
  // GUI_NORMAL: a game's window, without Qt's image-viewer toolbar and status bar (zoom, "Save
  // current image"), which also leaves the frame drawn 1:1.
  cv::namedWindow(title_, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
}

HighguiWindow::~HighguiWindow() {
  cv::destroyWindow(title_);
  cv::waitKey(1);  // lets the backend process the close
}

void HighguiWindow::show(const cv::Mat& frame) {
  if (help_.empty()) {
    cv::imshow(title_, frame);
  } else {
    frame.copyTo(with_help_);
    draw_help(with_help_, help_);
    cv::imshow(title_, with_help_);
  }
  shown_ = true;
}

int HighguiWindow::wait_key(int ms) { return cv::waitKeyEx(std::max(1, ms)); }

bool HighguiWindow::closed() const {
  return shown_ && cv::getWindowProperty(title_, cv::WND_PROP_VISIBLE) < 1.0;
}

}  // namespace bc
