#pragma once
// The off-screen renderer: draws one frame of an episode from the Scene and TickRecords alone, so
// that `replay` (which has only the log) draws exactly the frames `run` drew.
//
// Smooth video: a tick lasts dt, and real-time playback needs >= 30 frames per simulated second, so
// each tick t is shown as S = ceil(30 dt) sub-frames (sub_frames(dt); 3 at dt = 0.1) at
// alpha = s / S, s = 0..S-1, between the records of t and t+1, plus one final frame for state T:
// an episode of T ticks gives T * S + 1 frames at S / dt frames per second. Only the motion of the
// bodies (balloon truth, robot base, heading and joints, hence links and end effector) is
// interpolated; what was sampled or decided at tick t (observation, estimate, covariance, goal,
// particles, plan, HUD values) is held for the whole tick, since it does not exist between ticks.
// A differential base is drawn with a spoke from its centre to its rim along its heading.
#include <functional>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "app/render_settings.hpp"
#include "app/sim/tick_record.hpp"
#include "engine/scene.hpp"

namespace bc {

// World metres to image pixels: uniform scale, y up. The one transform every drawing goes through.
struct Camera {
  double scale = 100.0;    // px per m
  double origin_x = 0.0;   // pixel column of world x = 0
  double origin_y = 0.0;   // pixel row of world y = 0 (rows grow downwards, y upwards)

  // Fits the world rectangle [0, size] into the pixel box (x0, y0, w, h), centred, `margin` px inside.
  static Camera fit(const Vec2& world_size, double x0, double y0, double w, double h, double margin);

  // Continuous pixel coordinates of a world point: (column, row); pixel (i, j) covers [i, i+1).
  cv::Point2d to_pixel(const Vec2& p) const { return {origin_x + scale * p.x(), origin_y - scale * p.y()}; }
  double to_pixels(double metres) const { return scale * metres; }
};

// Colours (BGR). The estimate's blue and the goal's green are used by nothing else, so that tests can
// find them by exact value.
namespace colors {
inline const cv::Scalar kBackground(255, 255, 255);
inline const cv::Scalar kFloor(246, 246, 242);
inline const cv::Scalar kWall(40, 40, 40);
inline const cv::Scalar kObstacle(70, 70, 70);
inline const cv::Scalar kRobotBase(200, 160, 120);
inline const cv::Scalar kRobotEdge(90, 60, 30);
inline const cv::Scalar kLink(60, 110, 180);
inline const cv::Scalar kEndEffector(20, 20, 20);
inline const cv::Scalar kBalloon(40, 40, 220);
inline const cv::Scalar kNoiseScale(150, 150, 150);
inline const cv::Scalar kObservation(0, 0, 0);
inline const cv::Scalar kEstimate(255, 0, 0);
inline const cv::Scalar kGoal(0, 170, 0);
inline const cv::Scalar kParticle(200, 170, 230);
inline const cv::Scalar kPlan(200, 0, 200);
inline const cv::Scalar kFlash(0, 200, 255);
inline const cv::Scalar kText(30, 30, 30);
}  // namespace colors

class Renderer {
 public:
  explicit Renderer(const Scene& scene, const RenderSettings& settings = {});

  const Camera& camera() const { return camera_; }
  const RenderSettings& settings() const { return settings_; }
  Overlays& overlays() { return settings_.overlays; }
  cv::Size size() const { return {settings_.width, settings_.height}; }

  // Draws the frame into `out` (reallocated to width x height CV_8UC3 if needed). A pure function of
  // the scene, the settings and `in`: the same input gives the same bytes.
  void draw(const FrameInput& in, cv::Mat& out) const;

 private:
  void draw_static(cv::Mat& img) const;
  void draw_hud(const FrameInput& in, const TickRecord& r, double t, cv::Mat& img) const;

  Scene scene_;
  RenderSettings settings_;
  Camera camera_;
  cv::Mat background_;  // walls and obstacles, drawn once
};

// Feeds records one at a time (t = 0..k, the last one the final state) and emits every frame of the
// scheme above in order: the S frames of tick t are drawn once record t+1 has arrived, the final
// frame on finish(). Shared by run and replay, so both produce the same frame sequence.
class FrameStream {
 public:
  // `frame`: the image, the tick of record a, the sub-frame index s (0..S-1; 0 for the final frame)
  // and whether it is the final frame.
  using Sink = std::function<void(const cv::Mat& frame, int tick, int sub, bool final)>;

  FrameStream(const Renderer& renderer, double dt, Sink sink);

  // `want(tick, sub, final)` says whether a frame is needed at all (PNG-only runs skip the rest).
  void set_filter(std::function<bool(int tick, int sub, bool final)> want) { want_ = std::move(want); }

  // An extra HUD line for the frames drawn from now on (play's score).
  void set_hud_note(std::string note) { hud_note_ = std::move(note); }

  void push(const TickRecord& r);
  void finish();

  int frames() const { return frames_; }
  double draw_seconds() const { return draw_seconds_; }
  int sub_frames() const { return sub_; }

 private:
  void emit(const TickRecord& a, const TickRecord* b, int sub, bool final);

  const Renderer& renderer_;
  int sub_;
  Sink sink_;
  std::function<bool(int, int, bool)> want_;
  std::optional<TickRecord> prev_;
  std::optional<int> caught_at_;
  std::string hud_note_;
  cv::Mat frame_;
  int frames_ = 0;
  double draw_seconds_ = 0.0;
};

}  // namespace bc
