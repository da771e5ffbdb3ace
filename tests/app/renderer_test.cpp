// The renderer: the camera transform, the overlays found by their colours at the camera projection
// of what they show, the 1-sigma ellipse's axes and orientation (y up), and sub-frame interpolation.
#include <gtest/gtest.h>

#include <cmath>

#include "app/renderer.hpp"
#include "app_test_util.hpp"

namespace bc {
namespace {

cv::Vec3b px(const cv::Mat& img, double col, double row) {
  return img.at<cv::Vec3b>(static_cast<int>(std::floor(row)), static_cast<int>(std::floor(col)));
}
bool is(const cv::Vec3b& p, const cv::Scalar& c) { return p[0] == c[0] && p[1] == c[1] && p[2] == c[2]; }
// Mostly blue: what an anti-aliased line of the estimate's colour leaves on the light floor.
bool bluish(const cv::Vec3b& p) { return p[0] > 200 && p[1] < 150 && p[2] < 150 && p[0] - p[1] > 80; }
bool any_bluish_near(const cv::Mat& img, double col, double row, int r = 1) {
  for (int dr = -r; dr <= r; ++dr) {
    for (int dc = -r; dc <= r; ++dc) {
      if (bluish(px(img, col + dc, row + dr))) return true;
    }
  }
  return false;
}

TEST(Camera, MapsThePaperWorldIntoTheFrameBelowTheHudWithYUp) {
  // 800x800 with an 80 px HUD strip and a 12 px margin: the 6 m world gets min(776, 696) / 6 = 116 px/m,
  // centred: columns 52..748, rows 92..788.
  const Renderer r(paper_scene());
  const Camera& c = r.camera();
  EXPECT_DOUBLE_EQ(c.scale, 116.0);
  const cv::Point2d o = c.to_pixel(Vec2(0.0, 0.0));
  const cv::Point2d top_right = c.to_pixel(Vec2(6.0, 6.0));
  EXPECT_DOUBLE_EQ(o.x, 52.0);
  EXPECT_DOUBLE_EQ(o.y, 788.0);
  EXPECT_DOUBLE_EQ(top_right.x, 748.0);
  EXPECT_DOUBLE_EQ(top_right.y, 92.0);
}

TEST(Renderer, DrawsTheEstimateBlueAndTheGoalGreenAtTheirCameraProjections) {
  const Scene scene = paper_scene();
  const Renderer r(scene);
  const TickRecord rec = test::synthetic_record(scene, 3);
  cv::Mat img;
  r.draw({&rec, nullptr, 0.0, std::nullopt, ""}, img);
  ASSERT_EQ(img.type(), CV_8UC3);
  ASSERT_EQ(img.cols, 800);
  ASSERT_EQ(img.rows, 800);
  // Projections by hand: column 52 + 116 x, row 788 - 116 y.
  const double ec = 52 + 116 * 3.0, er = 788 - 116 * 1.0;  // estimate (3, 1)
  const double gc = 52 + 116 * 1.0, gr = 788 - 116 * 5.0;  // goal (1, 5)
  for (int d = -2; d <= 2; ++d) {
    EXPECT_TRUE(is(px(img, ec + d, er), colors::kEstimate)) << "column offset " << d;
    EXPECT_TRUE(is(px(img, ec, er + d), colors::kEstimate)) << "row offset " << d;
    EXPECT_TRUE(is(px(img, gc + d, gr), colors::kGoal)) << "column offset " << d;
    EXPECT_TRUE(is(px(img, gc, gr + d), colors::kGoal)) << "row offset " << d;
  }
  // Nothing of either colour where neither is.
  EXPECT_FALSE(is(px(img, ec + 40, er), colors::kEstimate));
  EXPECT_FALSE(is(px(img, gc + 40, gr), colors::kGoal));
}

TEST(Renderer, OverlaysSwitchOff) {
  const Scene scene = paper_scene();
  RenderSettings s;
  s.overlays.estimate = false;
  s.overlays.goal = false;
  const Renderer r(scene, s);
  const TickRecord rec = test::synthetic_record(scene, 3);
  cv::Mat img;
  r.draw({&rec, nullptr, 0.0, std::nullopt, ""}, img);
  EXPECT_TRUE(is(px(img, 52 + 116 * 3.0, 788 - 116 * 1.0), colors::kFloor));
  EXPECT_TRUE(is(px(img, 52 + 116 * 1.0, 788 - 116 * 5.0), colors::kFloor));
}

TEST(Renderer, TheUncertaintyEllipseHasOneSigmaSemiAxesAlongTheCovariancesEigenvectors) {
  // Sigma built from chosen axes: sigma_1 = 0.3 m along (1, 1)/sqrt2 (45 degrees, up and right in the
  // world), sigma_2 = 0.1 m along (1, -1)/sqrt2.
  const double s1 = 0.3, s2 = 0.1;
  const double a = 0.5 * (s1 * s1 + s2 * s2), b = 0.5 * (s1 * s1 - s2 * s2);
  const Scene scene = paper_scene();
  const Renderer r(scene);
  TickRecord rec = test::synthetic_record(scene, 3);
  rec.estimate = Vec4(3.0, 1.2, 0.0, 0.0);
  rec.cov = Mat4::Identity() * 0.01;
  rec.cov.topLeftCorner<2, 2>() << a, b, b, a;
  cv::Mat img;
  r.draw({&rec, nullptr, 0.0, std::nullopt, ""}, img);
  const double cc = 52 + 116 * 3.0, cr = 788 - 116 * 1.2;
  const double k = 116 / std::sqrt(2.0);  // px per m along a diagonal, per axis
  // The ends of the major axis: up-right and down-left in the image (rows grow downwards).
  EXPECT_TRUE(any_bluish_near(img, cc + k * s1, cr - k * s1));
  EXPECT_TRUE(any_bluish_near(img, cc - k * s1, cr + k * s1));
  // The ends of the minor axis.
  EXPECT_TRUE(any_bluish_near(img, cc + k * s2, cr + k * s2));
  EXPECT_TRUE(any_bluish_near(img, cc - k * s2, cr - k * s2));
  // Along the minor direction, at the major length, there is nothing: the ellipse is not a circle and
  // not mirrored.
  EXPECT_FALSE(any_bluish_near(img, cc + k * s1, cr + k * s1, 3));
  EXPECT_FALSE(any_bluish_near(img, cc - k * s1, cr - k * s1, 3));
  // Inside along the major axis, halfway out: floor.
  EXPECT_FALSE(any_bluish_near(img, cc + k * s1 * 0.6, cr - k * s1 * 0.6, 0));
}

TEST(Renderer, SubFramesInterpolateTheBalloonBetweenTicks) {
  // dt 0.1 s needs ceil(30 * 0.1) = 3 sub-frames for 30 frames per simulated second.
  EXPECT_EQ(sub_frames(0.1), 3);
  EXPECT_EQ(sub_frames(0.05), 2);
  EXPECT_EQ(sub_frames(1.0 / 30.0), 1);
  EXPECT_DOUBLE_EQ(video_fps(0.1), 30.0);

  const Scene scene = paper_scene();
  const Renderer r(scene);
  TickRecord a = test::synthetic_record(scene, 3), b = test::synthetic_record(scene, 4);
  a.balloon = Vec4(3.0, 3.0, 0, 0);
  b.balloon = Vec4(3.6, 3.0, 0, 0);
  cv::Mat img;
  r.draw({&a, &b, 1.0 / 3.0, std::nullopt, ""}, img);
  // A third of the way: the centre at x = 3.2; the balloon (radius 0.125 m) covers 3.2 +- 0.1 but not
  // 3.0 or 3.35.
  const double row = 788 - 116 * 3.0;
  EXPECT_TRUE(is(px(img, 52 + 116 * 3.2, row), colors::kBalloon));
  EXPECT_TRUE(is(px(img, 52 + 116 * 3.1, row), colors::kBalloon));
  EXPECT_TRUE(is(px(img, 52 + 116 * 3.3, row), colors::kBalloon));
  EXPECT_FALSE(is(px(img, 52 + 116 * 3.0, row), colors::kBalloon));
  EXPECT_FALSE(is(px(img, 52 + 116 * 3.35, row), colors::kBalloon));
}

TEST(FrameStream, EmitsSFramesPerTickPlusTheFinalOne) {
  const Scene scene = paper_scene();
  RenderSettings s;
  s.width = s.height = 160;
  const Renderer r(scene, s);
  std::vector<std::pair<int, int>> seen;
  int finals = 0;
  FrameStream fs(r, scene.dt, [&](const cv::Mat&, int tick, int sub, bool final) {
    seen.emplace_back(tick, sub);
    finals += final;
  });
  for (int t = 0; t <= 4; ++t) fs.push(test::synthetic_record(scene, t));
  fs.finish();
  // 4 ticks x 3 sub-frames + the final state.
  ASSERT_EQ(seen.size(), 13u);
  EXPECT_EQ(finals, 1);
  EXPECT_EQ(seen.front(), std::make_pair(0, 0));
  EXPECT_EQ(seen[5], std::make_pair(1, 2));
  EXPECT_EQ(seen.back(), std::make_pair(4, 0));
}

TEST(Renderer, SurvivesNonFiniteAndHugeValues) {
  const Scene scene = paper_scene();
  const Renderer r(scene);
  TickRecord rec = test::synthetic_record(scene, 3);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  rec.observation = Vec4(nan, inf, nan, nan);
  rec.estimate = Vec4(1e300, -1e300, 0, 0);
  rec.cov = Mat4::Identity() * 1e200;
  rec.goal = Vec2(nan, 1.0);
  rec.ee_path = {Vec2(inf, 0), Vec2(1, 1), Vec2(2, 2)};
  rec.particles = {Vec2(nan, nan), Vec2(1e12, 1e12)};
  cv::Mat img;
  r.draw({&rec, nullptr, 0.0, std::nullopt, ""}, img);
  rec.estimate = Vec4(3.0, 1.0, 0, 0);
  rec.cov(0, 0) = nan;
  r.draw({&rec, nullptr, 0.0, std::nullopt, ""}, img);
  EXPECT_EQ(img.cols, 800);
}

}  // namespace
}  // namespace bc
