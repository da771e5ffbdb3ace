#pragma once
// The Window of app/window.hpp through OpenCV highgui, in the drawing module.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "app/window.hpp"

namespace bc {

// Draws `lines` over `frame` (8-bit BGR) in a darkened box at its top left and returns that box: the
// only pixels it changes. Long lines are wrapped at spaces to fit the frame's width.
cv::Rect draw_help(cv::Mat& frame, const std::vector<std::string>& lines);

class HighguiWindow final : public Window {
 public:
  explicit HighguiWindow(std::string title);
  ~HighguiWindow() override;
  HighguiWindow(const HighguiWindow&) = delete;
  HighguiWindow& operator=(const HighguiWindow&) = delete;

  void show(const cv::Mat& frame) override;
  int wait_key(int ms) override;
  bool closed() const override;
  void set_help(const std::vector<std::string>& lines) override { help_ = lines; }

 private:
  std::string title_;
  bool shown_ = false;
  std::vector<std::string> help_;
  cv::Mat with_help_;  // the frame with the help drawn over it
};

}  // namespace bc
