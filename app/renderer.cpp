#include "app/renderer.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace bc {
namespace {

// Sub-pixel drawing: OpenCV takes fixed-point coordinates with this many fractional bits, so that
// interpolated motion moves smoothly instead of in whole-pixel jumps.
constexpr int kShift = 4;
constexpr double kOne = 1 << kShift;
// Coordinates beyond this many pixels are not drawn (a diverged estimate or a NaN must not send
// OpenCV into huge loops or undefined integer conversions).
constexpr double kMaxPixel = 1.0e5;

bool finite(const Vec2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

// A fixed-point pixel of a continuous pixel position; false when it is not drawable. Pixel (i, j)
// covers [i, i+1), and OpenCV's integer point (i, j) is the pixel's centre, hence the -0.5.
bool fixed(const cv::Point2d& p, cv::Point& q) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || std::abs(p.x) > kMaxPixel || std::abs(p.y) > kMaxPixel) {
    return false;
  }
  q = cv::Point(static_cast<int>(std::lround((p.x - 0.5) * kOne)), static_cast<int>(std::lround((p.y - 0.5) * kOne)));
  return true;
}

int fixed_len(double px) { return static_cast<int>(std::lround(std::clamp(px, 0.0, kMaxPixel) * kOne)); }

void disc(cv::Mat& img, const Camera& cam, const Vec2& p, double radius_px, const cv::Scalar& c) {
  cv::Point q;
  if (finite(p) && fixed(cam.to_pixel(p), q)) cv::circle(img, q, fixed_len(radius_px), c, cv::FILLED, cv::LINE_AA, kShift);
}

void ring(cv::Mat& img, const Camera& cam, const Vec2& p, double radius_px, const cv::Scalar& c, int thickness) {
  cv::Point q;
  if (finite(p) && fixed(cam.to_pixel(p), q)) cv::circle(img, q, fixed_len(radius_px), c, thickness, cv::LINE_AA, kShift);
}

void segment(cv::Mat& img, const Camera& cam, const Vec2& a, const Vec2& b, const cv::Scalar& c, int thickness) {
  cv::Point qa, qb;
  if (finite(a) && finite(b) && fixed(cam.to_pixel(a), qa) && fixed(cam.to_pixel(b), qb)) {
    cv::line(img, qa, qb, c, thickness, cv::LINE_AA, kShift);
  }
}

// A world rectangle by its corners, filled or outlined.
void rect(cv::Mat& img, const Camera& cam, const Vec2& lo, const Vec2& hi, const cv::Scalar& c, int thickness) {
  const Vec2 corners[4] = {lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())};
  std::vector<cv::Point> pts(4);
  for (int i = 0; i < 4; ++i) {
    if (!finite(corners[i]) || !fixed(cam.to_pixel(corners[i]), pts[static_cast<std::size_t>(i)])) return;
  }
  if (thickness == cv::FILLED) {
    cv::fillConvexPoly(img, pts, c, cv::LINE_AA, kShift);
  } else {
    cv::polylines(img, pts, true, c, thickness, cv::LINE_AA, kShift);
  }
}

Vec2 lerp(const Vec2& a, const Vec2& b, double alpha) { return (1.0 - alpha) * a + alpha * b; }

void text(cv::Mat& img, const std::string& s, int x, int y, double scale = 0.5, const cv::Scalar& c = colors::kText) {
  cv::putText(img, s, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buf[256];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

}  // namespace

Camera Camera::fit(const Vec2& world_size, double x0, double y0, double w, double h, double margin) {
  Camera c;
  const double sx = (w - 2.0 * margin) / world_size.x();
  const double sy = (h - 2.0 * margin) / world_size.y();
  c.scale = std::max(1e-6, std::min(sx, sy));
  c.origin_x = x0 + 0.5 * (w - c.scale * world_size.x());
  c.origin_y = y0 + 0.5 * (h + c.scale * world_size.y());
  return c;
}

Renderer::Renderer(const Scene& scene, const RenderSettings& settings) : scene_(scene), settings_(settings) {
  settings_.width = std::max(settings_.width, 16);
  settings_.height = std::max(settings_.height, 16);
  settings_.hud_height = std::clamp(settings_.hud_height, 0, settings_.height / 2);
  camera_ = Camera::fit(scene_.world_size, 0.0, settings_.hud_height, settings_.width,
                        settings_.height - settings_.hud_height, 12.0);
  background_ = cv::Mat(settings_.height, settings_.width, CV_8UC3, colors::kBackground);
  draw_static(background_);
}

void Renderer::draw_static(cv::Mat& img) const {
  const Camera& cam = camera_;
  const Vec2 size = scene_.world_size;
  rect(img, cam, Vec2::Zero(), size, colors::kFloor, cv::FILLED);
  // The walls sit on the border of the world rectangle: drawn just outside it.
  const double w = 4.0 / cam.scale;  // 4 px in metres
  rect(img, cam, Vec2(-w, -w), Vec2(size.x() + w, 0.0), colors::kWall, cv::FILLED);
  rect(img, cam, Vec2(-w, size.y()), Vec2(size.x() + w, size.y() + w), colors::kWall, cv::FILLED);
  rect(img, cam, Vec2(-w, 0.0), Vec2(0.0, size.y()), colors::kWall, cv::FILLED);
  rect(img, cam, Vec2(size.x(), 0.0), Vec2(size.x() + w, size.y()), colors::kWall, cv::FILLED);
  for (const Rect& r : scene_.obstacles) {
    rect(img, cam, r.center - 0.5 * r.size, r.center + 0.5 * r.size, colors::kObstacle, cv::FILLED);
  }
}

void Renderer::draw(const FrameInput& in, cv::Mat& out) const {
  background_.copyTo(out);
  if (in.a == nullptr) return;
  const TickRecord& a = *in.a;
  const bool moving = in.b != nullptr && in.alpha > 0.0;
  const double alpha = moving ? std::clamp(in.alpha, 0.0, 1.0) : 0.0;
  const TickRecord& b = moving ? *in.b : a;
  const Camera& cam = camera_;
  const Overlays& ov = settings_.overlays;
  const RobotParams& rp = scene_.robot;

  const Vec2 balloon = moving ? lerp(a.balloon.head<2>(), b.balloon.head<2>(), alpha) : Vec2(a.balloon.head<2>());
  // Every entry of the state moves linearly, a differential base's heading too: the model never wraps
  // it, so two ticks' headings differ by that tick's turn alone.
  const RobotState robot = moving ? RobotState((1.0 - alpha) * a.robot + alpha * b.robot) : a.robot;
  const RobotPose pose = robot_pose(rp, robot);
  const Vec2 base = pose.base;
  const Vec2 elbow = pose.elbow;
  const Vec2 ee = pose.end_effector;
  const double t = a.t + alpha * scene_.dt;

  if (ov.particles) {
    for (const Vec2& p : a.particles) disc(out, cam, p, 1.6, colors::kParticle);
  }
  if (ov.plan && !a.ee_path.empty()) {
    std::vector<cv::Point> pts;
    pts.reserve(a.ee_path.size() + 1);
    cv::Point q;
    if (finite(a.ee) && fixed(cam.to_pixel(a.ee), q)) pts.push_back(q);
    for (const Vec2& p : a.ee_path) {
      if (finite(p) && fixed(cam.to_pixel(p), q)) pts.push_back(q);
    }
    if (pts.size() >= 2) cv::polylines(out, pts, false, colors::kPlan, 1, cv::LINE_AA, kShift);
  }
  if (ov.goal) disc(out, cam, a.goal, 5.0, colors::kGoal);

  // The robot: base disc, two links, the end effector as a hollow square.
  disc(out, cam, base, cam.to_pixels(rp.base_radius), colors::kRobotBase);
  ring(out, cam, base, cam.to_pixels(rp.base_radius), colors::kRobotEdge, 2);
  if (rp.drive == Drive::kDifferential) {
    // The way the base faces: a spoke from its centre to its rim along the heading.
    const Vec2 facing(std::cos(pose.heading), std::sin(pose.heading));
    segment(out, cam, base, base + rp.base_radius * facing, colors::kRobotEdge, 3);
  }
  segment(out, cam, base, elbow, colors::kLink, 5);
  // Link 2 is solid up to the gripper (RobotParams::gripper, no collision shape), drawn thin.
  const double l2 = rp.links[1];
  const double solid = l2 > 0.0 ? std::clamp((l2 - rp.gripper) / l2, 0.0, 1.0) : 1.0;
  const Vec2 grip = elbow + solid * (ee - elbow);
  segment(out, cam, elbow, grip, colors::kLink, 4);
  segment(out, cam, grip, ee, colors::kRobotEdge, 2);
  disc(out, cam, elbow, 4.0, colors::kRobotEdge);
  const double half = 0.06;  // m, half side of the end-effector square
  rect(out, cam, ee - Vec2(half, half), ee + Vec2(half, half), colors::kEndEffector, 2);

  // The balloon at its true position, at its true size.
  disc(out, cam, balloon, cam.to_pixels(scene_.balloon.radius), colors::kBalloon);

  if (ov.ring) {
    // The paper's uncertainty scale: the observation noise's 1 sigma around the truth, then the sample.
    const double sigma = scene_.observation_noise * (a.robot.head<2>() - a.balloon.head<2>()).norm();
    ring(out, cam, balloon, cam.to_pixels(sigma), colors::kNoiseScale, 1);
    const double mark = 0.6 * scene_.balloon.radius;  // m, the observation's ring radius
    if (a.observation_lost == ObservationLoss::kNone) {
      ring(out, cam, a.observation.head<2>(), cam.to_pixels(mark), colors::kObservation, 2);
    } else {
      // No observation this tick: the observation's mark crossed out, on the balloon it did not see.
      segment(out, cam, balloon - Vec2(mark, mark), balloon + Vec2(mark, mark), colors::kObservation, 2);
      segment(out, cam, balloon - Vec2(mark, -mark), balloon + Vec2(mark, -mark), colors::kObservation, 2);
    }
  }
  if (ov.estimate && a.has_estimate) {
    const Vec2 e = a.estimate.head<2>();
    const Mat2 P = a.cov.topLeftCorner<2, 2>();
    cv::Point q;
    if (finite(e) && P.allFinite() && fixed(cam.to_pixel(e), q)) {
      // The 1-sigma ellipse: semi-axes sqrt(eigenvalues), along the eigenvectors.
      Eigen::SelfAdjointEigenSolver<Mat2> eig(0.5 * (P + P.transpose()));
      if (eig.info() == Eigen::Success) {
        const Vec2 lambda = eig.eigenvalues().cwiseMax(0.0);
        const Vec2 major = eig.eigenvectors().col(1);
        // Image rows grow downwards, so the world angle changes sign.
        const double angle_deg = -std::atan2(major.y(), major.x()) * 180.0 / EIGEN_PI;
        const double limit = 4.0 * std::max(settings_.width, settings_.height);
        const int ax_major = fixed_len(std::min(cam.to_pixels(std::sqrt(lambda[1])), limit));
        const int ax_minor = fixed_len(std::min(cam.to_pixels(std::sqrt(lambda[0])), limit));
        if (std::isfinite(angle_deg)) {
          cv::ellipse(out, q, cv::Size(ax_major, ax_minor), angle_deg, 0.0, 360.0, colors::kEstimate, 1, cv::LINE_AA,
                      kShift);
        }
      }
      cv::circle(out, q, fixed_len(4.5), colors::kEstimate, cv::FILLED, cv::LINE_AA, kShift);
    }
  }

  if (in.caught_at) {
    // A flash for half a second from the catch: a ring growing from the catch radius, and the frame
    // of the world lit up, both fading.
    const double since = t - *in.caught_at * scene_.dt;
    const double duration = 0.5;
    if (since >= 0.0 && since < duration) {
      const double k = since / duration;
      const cv::Scalar c = colors::kFlash * (1.0 - k) + colors::kFloor * k;
      ring(out, cam, ee, cam.to_pixels(scene_.catch_radius * (1.0 + 2.0 * k)), c, 4);
      rect(out, cam, Vec2::Zero(), scene_.world_size, c, 6);
    }
  }

  if (ov.hud) draw_hud(in, a, t, out);
}

void Renderer::draw_hud(const FrameInput& in, const TickRecord& r, double t, cv::Mat& img) const {
  const int T = scene_.ticks();
  const bool final = in.b == nullptr;
  std::string status;
  if (final && r.tick >= T) {
    status = r.distance <= scene_.catch_radius ? format("success, eps %.3f m", r.distance)
                                               : format("miss, eps %.3f m", r.distance);
  } else if (final) {
    status = format("stopped at tick %d", r.tick);
  } else if (in.caught_at && *in.caught_at <= r.tick) {
    status = format("caught at tick %d", *in.caught_at);
  } else {
    status = "chasing";
  }
  // Overlays that reach past the world (a wide noise ring) must not run through the text.
  cv::rectangle(img, cv::Rect(0, 0, settings_.width, settings_.hud_height), colors::kBackground, cv::FILLED);
  const int x = 10;
  text(img, format("t %5.2f s   tick %d/%d   planner %s (%s)   %s", t, r.tick, T, r.planner.c_str(), r.mode.c_str(),
                   status.c_str()),
       x, 20);
  std::string line2 = format("d %.3f m   phi told %+.3f  true %+.3f   tick compute %.2f ms", r.distance, r.phi_told,
                             r.phi_true, r.tick_ms);
  // The planner's own forecast of a catch at T, for the planners that make one (ekf-pf).
  if (r.p_catch) line2 += format("   p(catch) %.2f", *r.p_catch);
  if (r.observation_lost != ObservationLoss::kNone) {
    line2 += std::string("   no observation (") + observation_loss_name(r.observation_lost) + ")";
  }
  // A strip of kHudNoteHeight px or more gives the note a line of its own (below the legend).
  const bool note_line = settings_.hud_height >= kHudNoteHeight;
  if (!in.hud_note.empty() && !note_line) line2 += "   " + in.hud_note;
  text(img, line2, x, 42);
  if (!in.hud_note.empty() && note_line) text(img, in.hud_note, x, 86);

  // The legend: one swatch per element drawn.
  const Overlays& ov = settings_.overlays;
  const int y = 64;
  int cx = x + 6;
  auto item = [&](const std::string& label, auto&& swatch) {
    swatch(cv::Point(cx, y - 4));
    text(img, label, cx + 12, y, 0.42);
    int base = 0;
    cx += 12 + cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.42, 1, &base).width + 22;
  };
  item("balloon", [&](cv::Point p) { cv::circle(img, p, 6, colors::kBalloon, cv::FILLED, cv::LINE_AA); });
  if (ov.ring) item("observation", [&](cv::Point p) { cv::circle(img, p, 5, colors::kObservation, 2, cv::LINE_AA); });
  if (ov.estimate) item("estimate", [&](cv::Point p) { cv::circle(img, p, 4, colors::kEstimate, cv::FILLED, cv::LINE_AA); });
  if (ov.goal) item("goal", [&](cv::Point p) { cv::circle(img, p, 5, colors::kGoal, cv::FILLED, cv::LINE_AA); });
  if (ov.particles) item("particles", [&](cv::Point p) { cv::circle(img, p, 2, colors::kParticle, cv::FILLED, cv::LINE_AA); });
  if (ov.plan) {
    item("plan", [&](cv::Point p) { cv::line(img, p - cv::Point(6, 0), p + cv::Point(6, 0), colors::kPlan, 1, cv::LINE_AA); });
  }
  item("end effector", [&](cv::Point p) { cv::rectangle(img, p - cv::Point(5, 5), p + cv::Point(5, 5), colors::kEndEffector, 2); });
}

FrameStream::FrameStream(const Renderer& renderer, double dt, Sink sink)
    : renderer_(renderer), sub_(bc::sub_frames(dt, renderer.settings().frames_per_second_min)), sink_(std::move(sink)) {}

void FrameStream::emit(const TickRecord& a, const TickRecord* b, int sub, bool final) {
  if (want_ && !want_(a.tick, sub, final)) return;
  FrameInput in;
  in.a = &a;
  in.b = b;
  in.alpha = b ? static_cast<double>(sub) / sub_ : 0.0;
  in.caught_at = caught_at_;
  in.hud_note = hud_note_;
  const auto t0 = std::chrono::steady_clock::now();
  renderer_.draw(in, frame_);
  draw_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++frames_;
  sink_(frame_, a.tick, sub, final);
}

void FrameStream::push(const TickRecord& r) {
  if (!caught_at_ && r.caught) caught_at_ = r.tick;
  if (prev_) {
    for (int s = 0; s < sub_; ++s) emit(*prev_, &r, s, false);
  }
  prev_ = r;
}

void FrameStream::finish() {
  if (prev_) emit(*prev_, nullptr, 0, true);
  prev_.reset();
}

}  // namespace bc
