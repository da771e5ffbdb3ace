// The wind field of Appendix II against hand-worked values and an independent implementation's table.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "planning/model/wind_field.hpp"

namespace bc {
namespace {

WindField paper_field(FrictionLaw law = FrictionLaw::kPaper) {
  WindField f;
  f.friction_law = law;
  return f;
}

// The paper's four obstacles: the field disperses from their centres.
const std::vector<Rect> kPaperObstacles = {Rect{Vec2(2, 2), Vec2(0.4, 0.4)}, Rect{Vec2(4, 2), Vec2(0.4, 0.4)},
                                           Rect{Vec2(2, 4), Vec2(0.4, 0.4)}, Rect{Vec2(4, 4), Vec2(0.4, 0.4)}};

TEST(WindField, CircularIsUnitTangentCounterClockwise) {
  // At (3, 4) from the origin: [-4, 3] / 5.
  const Vec2 F = field_circular(Vec2(3, 4), 1e-4);
  EXPECT_NEAR(F.x(), -0.8, 1e-15);
  EXPECT_NEAR(F.y(), 0.6, 1e-15);
}

TEST(WindField, CentralPullsTowardTheCentre) {
  const Vec2 F = field_central(Vec2(1.5, -2.0));
  EXPECT_EQ(F.x(), -1.5);
  EXPECT_EQ(F.y(), 2.0);
}

TEST(WindField, DisperseFallsOffAsOneOverDistance) {
  // [x, y] / r^2 at (0, 2): [0, 0.5]; at (1, 1): [0.5, 0.5].
  EXPECT_NEAR(field_disperse(Vec2(0, 2), 1e-4).y(), 0.5, 1e-15);
  EXPECT_NEAR(field_disperse(Vec2(1, 1), 1e-4).x(), 0.5, 1e-15);
}

TEST(WindField, SofteningFloorsRadiusSquared) {
  // r^2 = 1e-6 < softening 1e-4: divide by 1e-4 (and by sqrt(1e-4) = 1e-2 in the circular field).
  const Vec2 d(1e-3, 0.0);
  EXPECT_NEAR(field_disperse(d, 1e-4).x(), 1e-3 / 1e-4, 1e-12);
  EXPECT_NEAR(field_circular(d, 1e-4).y(), 1e-3 / 1e-2, 1e-12);
  // At the origin the fields are finite (zero), not NaN.
  EXPECT_EQ(field_disperse(Vec2::Zero(), 1e-4).norm(), 0.0);
  EXPECT_EQ(field_circular(Vec2::Zero(), 1e-4).norm(), 0.0);
}

TEST(WindField, PaperFrictionIsSpeedSquaredTimesSignPerAxis) {
  // v = (0.6, -0.8): |v|^2 = 1, a_f = -0.3 * 1 * [1, -1].
  const Vec2 a = friction_accel(Vec2(0.6, -0.8), 0.3, FrictionLaw::kPaper);
  EXPECT_NEAR(a.x(), -0.3, 1e-15);
  EXPECT_NEAR(a.y(), 0.3, 1e-15);
  // A zero axis gets no friction on that axis.
  EXPECT_EQ(friction_accel(Vec2(0.0, 2.0), 0.3, FrictionLaw::kPaper).x(), 0.0);
}

TEST(WindField, QuadraticFrictionOpposesVelocity) {
  // v = (0.6, -0.8): -0.3 * 1 * v.
  const Vec2 a = friction_accel(Vec2(0.6, -0.8), 0.3, FrictionLaw::kQuadratic);
  EXPECT_NEAR(a.x(), -0.18, 1e-15);
  EXPECT_NEAR(a.y(), 0.24, 1e-15);
}

TEST(WindField, SumsTheWeightedFieldsAtAHandWorkedPoint) {
  // Centre (3,3), no obstacles, phi -1, weights 1, 1.2; p = (3, 5), at rest:
  // circular at d = (0, 2): [-1, 0]; times phi -1 -> [1, 0]. central: -1.2 * (0, 2) = (0, -2.4).
  WindField f;
  const Vec2 a = wind_accel(f, {}, -1.0, Vec4(3, 5, 0, 0));
  EXPECT_NEAR(a.x(), 1.0, 1e-15);
  EXPECT_NEAR(a.y(), -2.4, 1e-15);
}

TEST(WindField, DispersesFromEachObstaclesCentreWhateverItsSize) {
  // Dispersion alone (weight 1.2) at p = (3, 2) from obstacles centred at (2, 2) and (4, 3):
  // d = (1, 0), r^2 = 1 -> (1, 0); d = (-1, -1), r^2 = 2 -> (-0.5, -0.5); sum (0.5, -0.5) * 1.2.
  WindField f;
  f.w_circular = 0.0;
  f.w_central = 0.0;
  f.friction = 0.0;
  f.w_obstacles = 1.2;
  const Vec4 z(3, 2, 0, 0);
  for (const Vec2& size : {Vec2(0.4, 0.4), Vec2(1.0, 0.2)}) {
    const Vec2 a = wind_accel(f, {Rect{Vec2(2, 2), Vec2(0.4, 0.4)}, Rect{Vec2(4, 3), size}}, 1.0, z);
    EXPECT_NEAR(a.x(), 0.6, 1e-15);
    EXPECT_NEAR(a.y(), -0.6, 1e-15);
  }
  // No obstacles, no dispersion.
  EXPECT_EQ(wind_accel(f, {}, 1.0, z), Vec2::Zero());
}

TEST(WindField, MatchesTheIndependentReferenceTable) {
  std::ifstream in(std::string(BC_TEST_DATA_DIR) + "/wind-field-reference.csv");
  ASSERT_TRUE(in.good());
  std::string line;
  int rows = 0;
  double worst = 0.0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("friction_law", 0) == 0) continue;
    std::stringstream ss(line);
    std::string law;
    std::getline(ss, law, ',');
    double v[7];
    for (double& x : v) {
      std::string cell;
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    const WindField f = paper_field(law == "paper" ? FrictionLaw::kPaper : FrictionLaw::kQuadratic);
    const Vec2 a = wind_accel(f, kPaperObstacles, v[0], Vec4(v[1], v[2], v[3], v[4]));
    worst = std::max(worst, (a - Vec2(v[5], v[6])).cwiseAbs().maxCoeff());
    ++rows;
  }
  EXPECT_EQ(rows, 24);
  EXPECT_LT(worst, 1e-12);
}

}  // namespace
}  // namespace bc
