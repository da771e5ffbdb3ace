#pragma once
// The one door between the `balloon` command and everything that needs OpenCV: drawing frames,
// video, PNG files, the window and the evaluation's plot. Debian's OpenCV drags about 250 shared
// libraries (Qt, GDAL, HDF5, GStreamer, ...) into any process that links its imgcodecs, videoio or
// highgui, a quarter of a second before main(); so the command links none of it, and a command that
// draws nothing never pays for it. The drawing code is built twice from the same sources:
//   - as the module balloon-draw.so, which the command loads on the first call of draw_api()
//     (app/draw_loader.cpp), next to the executable in the build tree, or in ../lib/balloon when
//     installed;
//   - linked in (app/draw_linked.cpp, target bc_app), for the tests, the benchmarks and other
//     programs that call the drawing code directly.
// No OpenCV in this header: images cross it as references to the opaque cv::Mat.
#include <cstddef>
#include <memory>
#include <string>

#include "app/render_settings.hpp"
#include "app/sim/tick_record.hpp"
#include "engine/scene.hpp"

namespace cv {
class Mat;
}

namespace bc {

struct RenderOptions;  // app/frame_outputs.hpp
class Window;          // app/window.hpp
namespace eval {
struct EvalResult;  // app/eval/result.hpp
}

// The drawing half of FrameOutputs (app/frame_outputs.hpp): the renderer, the frame stream, the video
// and the PNG snapshots of one episode (app/frame_writer.hpp).
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void push(const TickRecord& r) = 0;
  virtual void finish() = 0;
  virtual void commit() = 0;
  virtual void discard() = 0;
  virtual void set_overlays(const Overlays& overlays) = 0;
  virtual void set_hud_note(std::string note) = 0;
  virtual int frames() const = 0;
  virtual int video_frames() const = 0;
  virtual int pngs() const = 0;
  virtual const std::string& codec() const = 0;
  virtual std::string speed_line() const = 0;
};

// Single frames on demand (play's snapshots and the window's still frames).
class FrameDrawer {
 public:
  virtual ~FrameDrawer() = default;
  // The frame of `in` with `overlays`, valid until the next call.
  virtual const cv::Mat& draw(const FrameInput& in, const Overlays& overlays) = 0;
};

class DrawApi {
 public:
  virtual ~DrawApi() = default;
  // Throws std::runtime_error as FrameOutputs' constructor documents.
  virtual std::unique_ptr<FrameSink> frame_sink(const Scene& scene, const RenderOptions& options) const = 0;
  virtual std::unique_ptr<FrameDrawer> frame_drawer(const Scene& scene, const RenderSettings& settings) const = 0;
  // Opens the window (call only when display_problem() is empty).
  virtual std::unique_ptr<Window> window(const std::string& title) const = 0;
  // Writes `image` as a PNG; false if it cannot.
  virtual bool write_png(const std::string& path, const cv::Mat& image) const = 0;
  // eval::write_plot (app/eval/plot.hpp) at its default size.
  virtual bool write_plot(const eval::EvalResult& result, const std::string& path) const = 0;
};

// The drawing code, loaded on the first call (the command) or linked in (bc_app). Throws
// std::runtime_error naming the module and where it was looked for when it cannot be loaded.
const DrawApi& draw_api();

// The drawing code of this build, as the module and bc_app both hand it out (app/draw_library.cpp).
const DrawApi& draw_library();

// Raised when what crosses the door changes meaning (app/draw_fingerprint.hpp).
constexpr int kDrawApiVersion = 3;  // 2: Window::set_help; 3: TickRecord::p_catch

}  // namespace bc

// The module's one exported symbol: its DrawApi if it was built with `fingerprint`
// (app/draw_fingerprint.hpp), else null.
extern "C" const bc::DrawApi* bc_draw_module(std::size_t fingerprint);
