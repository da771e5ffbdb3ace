#include "app/highgui_window.hpp"

#include <algorithm>
#include <opencv2/highgui.hpp>

namespace bc {

HighguiWindow::HighguiWindow(std::string title) : title_(std::move(title)) {
  cv::namedWindow(title_, cv::WINDOW_AUTOSIZE);
}

HighguiWindow::~HighguiWindow() {
  cv::destroyWindow(title_);
  cv::waitKey(1);  // lets the backend process the close
}

void HighguiWindow::show(const cv::Mat& frame) {
  cv::imshow(title_, frame);
  shown_ = true;
}

int HighguiWindow::wait_key(int ms) { return cv::waitKeyEx(std::max(1, ms)); }

bool HighguiWindow::closed() const {
  return shown_ && cv::getWindowProperty(title_, cv::WND_PROP_VISIBLE) < 1.0;
}

}  // namespace bc
