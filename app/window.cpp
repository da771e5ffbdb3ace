#include "app/window.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>

#include "app/draw_api.hpp"
#include "app/keys.hpp"

namespace bc {
namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

}  // namespace

std::optional<std::string> display_problem() {
  // An explicit Qt platform (offscreen, wayland, ...) is the user's choice: Qt reports its own errors.
  if (!env("QT_QPA_PLATFORM").empty()) return std::nullopt;
  const std::string display = env("DISPLAY");
  if (display.empty()) {
    if (!env("WAYLAND_DISPLAY").empty()) {
      return "no X display for the window: DISPLAY is not set (under Wayland, run with XWayland or set "
             "QT_QPA_PLATFORM=wayland)";
    }
    return "no display for the window: neither DISPLAY nor WAYLAND_DISPLAY is set (run without --window, or "
           "under xvfb-run)";
  }
  void* x11 = dlopen("libX11.so.6", RTLD_LAZY | RTLD_LOCAL);
  if (!x11) return std::nullopt;  // Qt may still reach the display some other way; let it try
  using Open = void* (*)(const char*);
  using Close = int (*)(void*);
  const auto open = reinterpret_cast<Open>(dlsym(x11, "XOpenDisplay"));
  const auto close = reinterpret_cast<Close>(dlsym(x11, "XCloseDisplay"));
  std::optional<std::string> problem;
  if (open && close) {
    if (void* d = open(nullptr)) {
      close(d);
    } else {
      problem = "cannot open the X display '" + display + "' for the window (run without --window, or under xvfb-run)";
    }
  }
  dlclose(x11);
  return problem;
}

std::optional<std::string> key_from_code(int code) {
  if (code < 0) return std::nullopt;
  switch (code) {
    case 0x250000: return std::string("left");
    case 0x260000: return std::string("up");
    case 0x270000: return std::string("right");
    case 0x280000: return std::string("down");
    default: break;
  }
  const int low = code & 0xffff;
  switch (low) {
    case 0xff51: return std::string("left");
    case 0xff52: return std::string("up");
    case 0xff53: return std::string("right");
    case 0xff54: return std::string("down");
    case 27: return std::string("q");
    case ' ': return std::string("space");
    default: break;
  }
  if (low >= 'A' && low <= 'Z') {
    const std::string k(1, static_cast<char>(low - 'A' + 'a'));
    return is_key_name(k) ? std::optional<std::string>(k) : std::nullopt;
  }
  if (low < 0x80) {
    const std::string k(1, static_cast<char>(low));
    if (is_key_name(k)) return k;
  }
  return std::nullopt;
}

std::unique_ptr<Window> open_window(const std::string& title) { return draw_api().window(title); }

}  // namespace bc
