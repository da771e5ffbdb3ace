// The drawing code behind app/draw_api.hpp, shared by the module and by bc_app.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "app/draw_api.hpp"
#include "app/eval/plot.hpp"
#include "app/frame_writer.hpp"
#include "app/highgui_window.hpp"
#include "app/renderer.hpp"

namespace bc {
namespace {

class RendererDrawer final : public FrameDrawer {
 public:
  RendererDrawer(const Scene& scene, const RenderSettings& settings) : renderer_(scene, settings) {}
  const cv::Mat& draw(const FrameInput& in, const Overlays& overlays) override {
    renderer_.overlays() = overlays;
    renderer_.draw(in, frame_);
    return frame_;
  }

 private:
  Renderer renderer_;
  cv::Mat frame_;
};

class DrawLibrary final : public DrawApi {
 public:
  std::unique_ptr<FrameSink> frame_sink(const Scene& scene, const RenderOptions& options) const override {
    return std::make_unique<FrameWriter>(scene, options);
  }
  std::unique_ptr<FrameDrawer> frame_drawer(const Scene& scene, const RenderSettings& settings) const override {
    return std::make_unique<RendererDrawer>(scene, settings);
  }
  std::unique_ptr<Window> window(const std::string& title) const override {
    return std::make_unique<HighguiWindow>(title);
  }
  bool write_png(const std::string& path, const cv::Mat& image) const override { return cv::imwrite(path, image); }
  bool write_plot(const eval::EvalResult& result, const std::string& path) const override {
    return eval::write_plot(result, path);
  }
};

}  // namespace

const DrawApi& draw_library() {
  static const DrawLibrary library;
  return library;
}

}  // namespace bc
