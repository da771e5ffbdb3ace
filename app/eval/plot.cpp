#include "app/eval/plot.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/eval/eval_files.hpp"
#include "app/eval/stats.hpp"
#include "app/io/text.hpp"

namespace bc::eval {
namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(120, 120, 120), kGrid(225, 225, 225), kWhite(255, 255, 255);
const cv::Scalar kRed(40, 40, 210);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar planner_colour(const std::string& name, std::size_t i) {
  if (name == "naive") return {110, 110, 110};
  if (name == "ekf") return {20, 140, 240};     // orange
  if (name == "ekf-pf") return {200, 110, 30};  // blue
  if (name == "oracle") return {60, 160, 40};   // green
  static const cv::Scalar extra[] = {{160, 60, 160}, {40, 160, 200}, {150, 150, 40}};
  return extra[i % 3];
}

enum class Align { kLeft, kCentre, kRight };

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& colour,
          Align align = Align::kLeft, int thickness = 1) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, thickness, &base);
  if (align == Align::kCentre) at.x -= sz.width / 2;
  if (align == Align::kRight) at.x -= sz.width;
  cv::putText(img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

// Text rotated by 90 degrees (reading upwards), centred on `centre`: for the y-axis labels.
void vertical_text(cv::Mat& img, const std::string& s, cv::Point centre, double scale, const cv::Scalar& colour) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &base);
  cv::Mat patch(sz.height + base + 4, sz.width + 4, CV_8UC3, kWhite);
  cv::putText(patch, s, cv::Point(2, sz.height + 2), kFont, scale, colour, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(patch, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect dst(centre.x - rotated.cols / 2, centre.y - rotated.rows / 2, rotated.cols, rotated.rows);
  const cv::Rect clipped = dst & cv::Rect(0, 0, img.cols, img.rows);
  if (clipped.area() > 0)
    rotated(cv::Rect(clipped.x - dst.x, clipped.y - dst.y, clipped.width, clipped.height)).copyTo(img(clipped));
}

void dashed_line(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness, int dash = 10) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  for (double s = 0; s < len; s += 2 * dash) {
    const double e = std::min(len, s + dash);
    const cv::Point p(a.x + static_cast<int>((b.x - a.x) * s / len), a.y + static_cast<int>((b.y - a.y) * s / len));
    const cv::Point q(a.x + static_cast<int>((b.x - a.x) * e / len), a.y + static_cast<int>((b.y - a.y) * e / len));
    cv::line(img, p, q, colour, thickness, cv::LINE_AA);
  }
}

// A log10 axis from lo to hi (both powers of ten) mapped to pixel rows [bottom, top].
struct LogAxis {
  double lo, hi;
  int bottom, top;
  int y(double v) const {
    const double f = (std::log10(std::clamp(v, lo, hi)) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
    return bottom - static_cast<int>(std::lround(f * (bottom - top)));
  }
};

// Text on a white box, readable over the dots.
void label(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& colour, Align align) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &base);
  if (align == Align::kCentre) at.x -= sz.width / 2;
  if (align == Align::kRight) at.x -= sz.width;
  cv::rectangle(img, {at.x - 3, at.y - sz.height - 3}, {at.x + sz.width + 3, at.y + base}, kWhite, cv::FILLED);
  cv::putText(img, s, at, kFont, scale, colour, 1, cv::LINE_AA);
}

// A length in m with three significant digits, or "< floor" below the axis' floor.
std::string metres(double v, double floor) {
  if (v < floor) return "< " + fmt("%g", floor) + " m";
  return fmt("%.3g", v) + " m";
}

// Below the figure, when some planner forecast p_catch: its reliability diagram at each calibration
// tick (observed catch rate per bin of p_catch against the bin's mean forecast; the diagonal is a
// calibrated forecast), with the Brier score, the constant forecast's and the ECE.
constexpr int kReliabilityHeight = 400;

void draw_reliability(cv::Mat& img, const EvalResult& r, const std::vector<PlannerCalibration>& cal, int y0) {
  const int width = img.cols;
  text(img, "Calibration of p_catch: observed catch rate per bin of the forecast (10 bins; dot area ~ trials)",
       {width / 2, y0 + 25}, 0.55, kBlack, Align::kCentre, 1);
  const int panels = kCalibrationTicks;
  const int side = std::min(260, (width - 60) / panels - 110);
  const int top = y0 + 55, bottom = top + side;
  for (int k = 0; k < panels; ++k) {
    const int x0 = 30 + k * ((width - 60) / panels) + 60, x1 = x0 + side;
    auto px = [&](double v) { return x0 + static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * side)); };
    auto py = [&](double v) { return bottom - static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * side)); };
    for (int g = 0; g <= 10; g += 2) {
      cv::line(img, {px(g / 10.0), top}, {px(g / 10.0), bottom}, kGrid, 1);
      cv::line(img, {x0, py(g / 10.0)}, {x1, py(g / 10.0)}, kGrid, 1);
      text(img, fmt("%g", g / 10.0), {px(g / 10.0), bottom + 16}, 0.38, kBlack, Align::kCentre);
      text(img, fmt("%g", g / 10.0), {x0 - 5, py(g / 10.0) + 4}, 0.38, kBlack, Align::kRight);
    }
    cv::rectangle(img, {x0, top}, {x1, bottom}, kGrey, 1);
    dashed_line(img, {x0, bottom}, {x1, top}, kGrey, 1, 6);
    const int tick = cal.front().ticks[static_cast<std::size_t>(k)];
    const std::string name = kCalibrationTickNames[static_cast<std::size_t>(k)];
    text(img, name == std::to_string(tick) ? "at tick " + name : "at " + name + " = tick " + std::to_string(tick),
         {(x0 + x1) / 2, top - 8}, 0.5, kBlack, Align::kCentre, 1);
    text(img, "p_catch", {(x0 + x1) / 2, bottom + 34}, 0.42, kGrey, Align::kCentre);
    vertical_text(img, "catch rate", {x0 - 42, (top + bottom) / 2}, 0.42, kGrey);
    int line_y = bottom + 54;
    for (std::size_t p = 0; p < cal.size(); ++p) {
      const Calibration& a = cal[p].at[static_cast<std::size_t>(k)];
      const cv::Scalar c = planner_colour(cal[p].planner, static_cast<std::size_t>(planner_index(r.planners, cal[p].planner)));
      std::vector<cv::Point> pts;
      for (const auto& b : a.bins) {
        if (b.n == 0) continue;
        const cv::Point at(px(b.p_mean), py(b.success_rate));
        pts.push_back(at);
        const int radius = std::max(2, static_cast<int>(std::lround(9.0 * std::sqrt(static_cast<double>(b.n) / std::max(a.n, 1)))));
        cv::circle(img, at, radius, c, cv::FILLED, cv::LINE_AA);
      }
      if (pts.size() > 1) cv::polylines(img, pts, false, c, 1, cv::LINE_AA);
      text(img, cal[p].planner + ": Brier " + fmt("%.4f", a.brier) + " (constant " + fmt("%.4f", a.brier_constant) +
                    "), ECE " + fmt("%.3f", a.ece),
           {(x0 + x1) / 2, line_y}, 0.4, c, Align::kCentre, 1);
      line_y += 18;
    }
  }
}

}  // namespace

cv::Mat render_plot(const EvalResult& r, int width, int height) {
  const auto cal = planner_calibration(r);
  cv::Mat img(height + (cal.empty() ? 0 : kReliabilityHeight), width, CV_8UC3, kWhite);
  if (!cal.empty()) draw_reliability(img, r, cal, height);
  const auto stats = planner_stats(r);
  const std::size_t P = r.planners.size();
  const int done = r.trials_completed();

  // ---- title ---------------------------------------------------------------------------------------
  std::string title = "Scene '" + r.scene + "': " + std::to_string(done) + " trials per planner, paired (trial i on seed " +
                      std::to_string(r.seed) + "+i for every planner)";
  text(img, title, {width / 2, 30}, 0.7, kBlack, Align::kCentre, 2);
  std::string sub = "catch radius " + fmt("%g", r.catch_radius) + " m, T = " + std::to_string(r.ticks) + " ticks of " +
                    fmt("%g", r.dt) + " s";
  if (r.interrupted) sub += "   INTERRUPTED: " + std::to_string(done) + " of " + std::to_string(r.trials) + " trials";
  else if (r.shard_count > 1)
    sub += "   shard " + std::to_string(r.shard_index) + "/" + std::to_string(r.shard_count) + " of " +
           std::to_string(r.trials) + " trials";
  text(img, sub, {width / 2, 55}, 0.5, r.interrupted ? kRed : kGrey, Align::kCentre);

  const int top = 115, bottom = height - 70;
  const int left_x0 = 95, left_x1 = static_cast<int>(width * 0.58);
  const int right_x0 = left_x1 + 90, right_x1 = width - 30;

  // ---- left: epsilon per planner ----------------------------------------------------------------
  double eps_min = r.catch_radius, eps_max = r.catch_radius;
  for (const auto& t : r.detail) {
    if (t.eps > 0) eps_min = std::min(eps_min, t.eps);
    eps_max = std::max(eps_max, t.eps);
  }
  LogAxis ax{std::max(1e-3, std::pow(10.0, std::floor(std::log10(std::min(eps_min, r.catch_radius / 3))))),
             std::pow(10.0, std::ceil(std::log10(eps_max * 1.05))), bottom, top};
  if (ax.hi <= ax.lo * 10) ax.hi = ax.lo * 10;
  text(img, "Final distance eps = d(T), one dot per trial (log scale)", {(left_x0 + left_x1) / 2, top - 30}, 0.55,
       kBlack, Align::kCentre, 1);
  text(img, "box: quartiles, thick line: median; values below " + fmt("%g", ax.lo) + " m are drawn on the floor",
       {(left_x0 + left_x1) / 2, top - 10}, 0.42, kGrey, Align::kCentre);
  for (double dec = ax.lo; dec <= ax.hi * 1.0001; dec *= 10) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = dec * m;
      if (v > ax.hi * 1.0001) break;
      const int y = ax.y(v);
      cv::line(img, {left_x0, y}, {left_x1, y}, m == 1.0 ? cv::Scalar(205, 205, 205) : kGrid, 1);
      text(img, (v == ax.lo ? "<= " : "") + fmt("%g", v), {left_x0 - 6, y + 5}, 0.45, kBlack, Align::kRight);
    }
  }
  vertical_text(img, "eps (m)", {16, (top + bottom) / 2}, 0.55, kBlack);
  cv::rectangle(img, {left_x0, top}, {left_x1, bottom}, kGrey, 1);

  const double slot = P > 0 ? static_cast<double>(left_x1 - left_x0) / static_cast<double>(P) : 1.0;
  cv::Mat dots = img.clone();
  for (std::size_t p = 0; p < P; ++p) {
    const int cx = left_x0 + static_cast<int>((static_cast<double>(p) + 0.5) * slot);
    const double half = std::min(60.0, 0.30 * slot);
    for (const auto& t : r.detail) {
      if (t.planner != r.planners[p]) continue;
      // Deterministic jitter by the trial's index (golden-ratio sequence): the same figure every time.
      const double f = std::fmod(static_cast<double>(t.trial) * 0.6180339887498949, 1.0) - 0.5;
      const cv::Point at(cx + static_cast<int>(f * 2 * half), ax.y(t.eps));
      cv::circle(dots, at, 3, planner_colour(r.planners[p], p), cv::FILLED, cv::LINE_AA);
    }
  }
  // Translucent dots show where many trials pile up.
  cv::addWeighted(dots, 0.45, img, 0.55, 0.0, img);
  const int ry = ax.y(r.catch_radius);
  for (std::size_t p = 0; p < P; ++p) {
    const int cx = left_x0 + static_cast<int>((static_cast<double>(p) + 0.5) * slot);
    const int bw = static_cast<int>(std::min(70.0, 0.42 * slot));
    std::vector<double> eps;
    for (const auto& t : r.detail)
      if (t.planner == r.planners[p]) eps.push_back(t.eps);
    if (!eps.empty()) {
      const int q1 = ax.y(percentile(eps, 0.25)), q3 = ax.y(percentile(eps, 0.75)), med = ax.y(median(eps));
      cv::rectangle(img, {cx - bw, q3}, {cx + bw, q1}, kBlack, 1, cv::LINE_AA);
      cv::line(img, {cx - bw, med}, {cx + bw, med}, kBlack, 3, cv::LINE_AA);
      text(img, "median " + metres(median(eps), ax.lo), {cx, bottom + 38}, 0.42, kGrey, Align::kCentre);
    }
    text(img, r.planners[p], {cx, bottom + 20}, 0.55, planner_colour(r.planners[p], p), Align::kCentre, 2);
  }
  dashed_line(img, {left_x0, ry}, {left_x1, ry}, kRed, 2);
  label(img, "catch radius " + fmt("%g", r.catch_radius) + " m", {left_x1 - 8, ry - 8}, 0.5, kRed, Align::kRight);

  // ---- right: success rates ----------------------------------------------------------------------
  text(img, "Success rate (eps <= " + fmt("%g", r.catch_radius) + " m)",
       {(right_x0 + right_x1) / 2, top - 30}, 0.55, kBlack, Align::kCentre, 1);
  text(img, "at the final tick T; whiskers: 95% Wilson interval", {(right_x0 + right_x1) / 2, top - 10}, 0.42, kGrey, Align::kCentre);
  auto sy = [&](double v) { return bottom - static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * (bottom - top))); };
  for (int k = 0; k <= 10; k += 2) {
    const int y = sy(k / 10.0);
    cv::line(img, {right_x0, y}, {right_x1, y}, kGrid, 1);
    text(img, std::to_string(k * 10) + "%", {right_x0 - 6, y + 5}, 0.45, kBlack, Align::kRight);
  }
  vertical_text(img, "success rate", {right_x0 - 62, (top + bottom) / 2}, 0.55, kBlack);
  cv::rectangle(img, {right_x0, top}, {right_x1, bottom}, kGrey, 1);
  const double rslot = P > 0 ? static_cast<double>(right_x1 - right_x0) / static_cast<double>(P) : 1.0;
  for (std::size_t p = 0; p < stats.size(); ++p) {
    const auto& s = stats[p];
    const int cx = right_x0 + static_cast<int>((static_cast<double>(p) + 0.5) * rslot);
    const int bw = static_cast<int>(std::min(45.0, 0.3 * rslot));
    const cv::Scalar c = planner_colour(s.planner, p);
    text(img, s.planner, {cx, bottom + 20}, 0.55, c, Align::kCentre, 2);
    if (s.episodes == 0) continue;
    const int y = sy(s.success_rate);
    cv::Mat bar = img.clone();
    cv::rectangle(bar, {cx - bw, y}, {cx + bw, bottom}, c, cv::FILLED);
    cv::addWeighted(bar, 0.6, img, 0.4, 0.0, img);
    const int lo = sy(s.success_ci95.first), hi = sy(s.success_ci95.second);
    cv::line(img, {cx, lo}, {cx, hi}, kBlack, 2, cv::LINE_AA);
    cv::line(img, {cx - 10, lo}, {cx + 10, lo}, kBlack, 2, cv::LINE_AA);
    cv::line(img, {cx - 10, hi}, {cx + 10, hi}, kBlack, 2, cv::LINE_AA);
    // The value sits above the interval, or inside the bar when the interval reaches the top.
    const std::string value = fmt("%.1f%%", 100.0 * s.success_rate);
    const std::string ci = "[" + fmt("%.1f", 100.0 * s.success_ci95.first) + ", " +
                           fmt("%.1f", 100.0 * s.success_ci95.second) + "]";
    if (hi - 34 > top) {
      text(img, value, {cx, hi - 22}, 0.5, kBlack, Align::kCentre, 1);
      text(img, ci, {cx, hi - 6}, 0.4, kGrey, Align::kCentre);
    } else {
      text(img, value, {cx, lo + 20}, 0.5, kBlack, Align::kCentre, 1);
      text(img, ci, {cx, lo + 36}, 0.4, kBlack, Align::kCentre);
    }
  }
  return img;
}

bool write_plot(const EvalResult& result, const std::string& path, int width, int height) {
  const cv::Mat img = render_plot(result, width, height);
  return write_atomically(path, [&](const std::string& temp) { return cv::imwrite(temp, img); });
}

}  // namespace bc::eval
