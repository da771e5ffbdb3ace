#pragma once
// The on-screen window of `balloon play --window` (OpenCV highgui). highgui (the Qt backend on
// Debian) aborts the whole process when it cannot reach a display, which nothing can catch: so
// display_problem() must be asked first, and a Window made only when it has no objection.
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace bc {

// Why no window can be opened here, or nothing: no DISPLAY (and no explicit QT_QPA_PLATFORM), or an
// X display that does not answer XOpenDisplay (libX11 is loaded at run time, so that the program
// does not link X11 itself).
std::optional<std::string> display_problem();

// The key name (app/keys.hpp) of a cv::waitKeyEx code, or nothing for keys outside the map.
// Arrows come as X11 keysyms (GTK and Qt backends: 0xff51..0xff54, possibly with modifier bits
// above 16) or as the Windows codes 0x250000..0x280000; upper-case letters give their lower case;
// Esc gives "q".
std::optional<std::string> key_from_code(int code);

class Window {
 public:
  // Opens the window (call only when display_problem() is empty).
  explicit Window(std::string title);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  void show(const cv::Mat& frame);
  // Waits up to `ms` (at least 1, which also lets the window repaint) for a key; the raw code or -1.
  int wait_key(int ms);
  // Whether the user closed the window.
  bool closed() const;

 private:
  std::string title_;
  bool shown_ = false;
};

}  // namespace bc
