// draw_api() for the `balloon` command: loads the drawing module (app/draw_api.hpp) on first use, from
// beside the executable (the build tree) or from BC_DRAW_MODULE_DIR relative to it (the installed
// tree: bin/balloon and lib/balloon/balloon-draw.so).
#include <dlfcn.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/draw_api.hpp"
#include "app/draw_fingerprint.hpp"

#ifndef BC_DRAW_MODULE_NAME
#error "BC_DRAW_MODULE_NAME: the file name of the drawing module (app/CMakeLists.txt)"
#endif
#ifndef BC_DRAW_MODULE_DIR
#error "BC_DRAW_MODULE_DIR: the installed module's directory relative to the executable's (app/CMakeLists.txt)"
#endif

namespace bc {
namespace {
namespace fs = std::filesystem;

constexpr const char* kNeededFor = "needed for video, PNG files, the plot and the window";

fs::path executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error(std::string("cannot find the drawing module (") + kNeededFor +
                                   "): /proc/self/exe: " + ec.message());
  return exe.parent_path();
}

const DrawApi& load() {
  const fs::path dir = executable_dir();
  const std::vector<fs::path> candidates = {dir / BC_DRAW_MODULE_NAME,
                                            (dir / BC_DRAW_MODULE_DIR / BC_DRAW_MODULE_NAME).lexically_normal()};
  std::string tried;
  for (const fs::path& path : candidates) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path.string();
      continue;
    }
    // Never closed: its objects live until the process ends.
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      throw std::runtime_error("cannot load the drawing module " + path.string() + " (" + kNeededFor +
                               "): " + (why ? why : "unknown error"));
    }
    using Entry = const DrawApi* (*)(std::size_t);
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, "bc_draw_module"));
    if (!entry) {
      throw std::runtime_error("the drawing module " + path.string() + " has no entry point bc_draw_module: not a module of balloon");
    }
    const DrawApi* api = entry(draw_api_fingerprint());
    if (!api) {
      throw std::runtime_error("the drawing module " + path.string() +
                               " was built from other sources than this balloon: rebuild both (target balloon)");
    }
    return *api;
  }
  throw std::runtime_error(std::string("the drawing module (") + kNeededFor + ") is missing: looked for " + tried +
                           "; build the target balloon, which builds it, or install both");
}

}  // namespace

const DrawApi& draw_api() {
  static const DrawApi& api = load();  // a failed load throws, and the next call tries again
  return api;
}

}  // namespace bc
