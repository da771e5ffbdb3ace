#pragma once
// The on-screen window of `balloon play --window` (OpenCV highgui, in the drawing module:
// app/highgui_window.cpp). highgui (the Qt backend on Debian) aborts the whole process when it
// cannot reach a display, which nothing can catch: so display_problem() must be asked first, and a
// Window opened only when it has no objection. No OpenCV here: frames come as the opaque cv::Mat.
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cv {
class Mat;
}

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
  virtual ~Window() = default;
  virtual void show(const cv::Mat& frame) = 0;
  // Waits up to `ms` (at least 1, which also lets the window repaint) for a key; the raw code or -1.
  virtual int wait_key(int ms) = 0;
  // Whether the user closed the window.
  virtual bool closed() const = 0;
  // Text drawn over every frame shown from now on (play's help, `h`); empty: none. Shown at the next
  // show().
  virtual void set_help(const std::vector<std::string>& lines) = 0;
};

// Opens the window through the drawing module (call only when display_problem() is empty).
std::unique_ptr<Window> open_window(const std::string& title);

}  // namespace bc
