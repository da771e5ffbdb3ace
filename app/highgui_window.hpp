#pragma once
// The Window of app/window.hpp through OpenCV highgui, in the drawing module.
#include <string>

#include "app/window.hpp"

namespace bc {

class HighguiWindow final : public Window {
 public:
  explicit HighguiWindow(std::string title);
  ~HighguiWindow() override;
  HighguiWindow(const HighguiWindow&) = delete;
  HighguiWindow& operator=(const HighguiWindow&) = delete;

  void show(const cv::Mat& frame) override;
  int wait_key(int ms) override;
  bool closed() const override;

 private:
  std::string title_;
  bool shown_ = false;
};

}  // namespace bc
