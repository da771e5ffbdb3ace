// balloon_catch._render: the C++ renderer and the video of `balloon run`, over bc_app (OpenCV).
// Imported only when an environment first renders or records a video, so that `import
// balloon_catch` does not load OpenCV's libraries. Scenes and records are _core's types (pybind11
// shares registered types between the modules of one process).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <opencv2/imgproc.hpp>
#include <string>

#include "app/frame_outputs.hpp"
#include "app/renderer.hpp"
#include "app/window.hpp"

namespace py = pybind11;
using namespace bc;

namespace {

// A frame as Gymnasium's rgb_array: height x width x 3, uint8, RGB (OpenCV draws BGR).
py::array_t<std::uint8_t> rgb_array(const cv::Mat& bgr) {
  py::array_t<std::uint8_t> a({static_cast<py::ssize_t>(bgr.rows), static_cast<py::ssize_t>(bgr.cols), static_cast<py::ssize_t>(3)});
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, a.mutable_data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return a;
}

// One still frame of a record, as `balloon run --png` draws the snapshot of its tick.
class Frames {
 public:
  explicit Frames(const Scene& scene) : renderer_(scene) {}
  // `final`: the episode's last frame (the HUD gives its outcome); otherwise the first sub-frame
  // of the record's tick, as a snapshot of `balloon run --png-every` shows it.
  py::array_t<std::uint8_t> draw(const TickRecord& record, std::optional<int> caught_at, bool final) {
    FrameInput in;
    in.a = &record;
    if (!final) in.b = &record;  // alpha 0: exactly `record`
    in.caught_at = caught_at;
    renderer_.draw(in, frame_);
    return rgb_array(frame_);
  }

 private:
  Renderer renderer_;
  cv::Mat frame_;
};

// The MP4 of an episode, fed its records t = 0..T as `balloon run --video` is; the file appears
// under its name only on commit().
class Video {
 public:
  Video(const Scene& scene, const std::string& path) {
    RenderOptions o;
    o.video = path;
    if (auto p = FrameOutputs::check(o, scene.ticks(), /*force=*/true)) throw py::value_error("video: " + *p);
    out_ = std::make_unique<FrameOutputs>(scene, o);
  }
  void push(const TickRecord& r) { out_->push(r); }
  void finish_and_commit() {
    out_->finish();
    out_->commit();
  }
  void discard() { out_->discard(); }
  int frames() const { return out_->video_frames(); }
  std::string codec() const { return out_->codec(); }

 private:
  std::unique_ptr<FrameOutputs> out_;
};

// render_mode="human": the frames in an OpenCV window, checked for a display first (highgui aborts
// the process without one).
class HumanWindow {
 public:
  explicit HumanWindow(const std::string& title) {
    if (auto p = display_problem()) throw std::runtime_error("render_mode='human': " + *p);
    window_ = open_window(title);
  }
  void show(const py::array_t<std::uint8_t, py::array::c_style>& rgb, int wait_ms) {
    if (!window_) return;
    cv::Mat in(static_cast<int>(rgb.shape(0)), static_cast<int>(rgb.shape(1)), CV_8UC3, const_cast<std::uint8_t*>(rgb.data()));
    cv::cvtColor(in, bgr_, cv::COLOR_RGB2BGR);
    window_->show(bgr_);
    window_->wait_key(wait_ms);
  }
  void close() { window_.reset(); }

 private:
  std::unique_ptr<Window> window_;
  cv::Mat bgr_;
};

}  // namespace

PYBIND11_MODULE(_render, m) {
  m.doc() = "balloon_catch's renderer and video writer (OpenCV), loaded on first use";
  py::module_::import("balloon_catch._core");  // registers Scene and TickRecord

  py::class_<Frames>(m, "Frames")
      .def(py::init<const Scene&>(), py::arg("scene"))
      .def("draw", &Frames::draw, py::arg("record"), py::arg("caught_at"), py::arg("final"));
  py::class_<Video>(m, "Video")
      .def(py::init<const Scene&, const std::string&>(), py::arg("scene"), py::arg("path"))
      .def("push", &Video::push)
      .def("finish_and_commit", &Video::finish_and_commit)
      .def("discard", &Video::discard)
      .def_property_readonly("frames", &Video::frames)
      .def_property_readonly("codec", &Video::codec);
  py::class_<HumanWindow>(m, "Window")
      .def(py::init<const std::string&>(), py::arg("title"))
      .def("show", &HumanWindow::show, py::arg("frame"), py::arg("wait_ms"))
      .def("close", &HumanWindow::close);
}
