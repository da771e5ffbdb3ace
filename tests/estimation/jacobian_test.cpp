// Every analytic Jacobian the filter uses, against central finite differences: the wind field's
// d a / d z and d a / d phi (both friction laws, at ordinary points, near an obstacle centre and on
// both sides of the softening floor), and the balloon model's smooth tick d z' / d z, d z' / d phi.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "engine/scene.hpp"
#include "planning/model/balloon_model.hpp"
#include "planning/model/wind_field.hpp"
#include "estimation/still_air.hpp"

namespace bc {
namespace {

WindField paper_field(FrictionLaw law) {
  WindField f = make_wind_field(paper_scene());
  f.friction_law = law;
  return f;
}

// The obstacles the paper's field disperses from.
const std::vector<Rect> kObstacles = paper_scene().obstacles;

struct Point {
  std::string what;
  Vec4 z;
  double h;  // finite-difference step, small against the distance to the softening floor
};

// Offsets from a centre c (wind centre (3, 3) or obstacle (2, 2)); softening 1e-4 m^2 is r = 0.01 m.
std::vector<Point> points() {
  return {
      {"ordinary", Vec4(3.7, 2.4, 0.4, -0.3), 1e-6},
      {"ordinary, fast", Vec4(1.2, 4.6, -1.3, 0.9), 1e-6},
      {"near an obstacle centre, above the floor", Vec4(2.0 + 0.0080, 2.0 + 0.0075, 0.2, 0.5), 1e-8},
      {"on an obstacle centre, below the floor", Vec4(2.0 + 0.004, 2.0 - 0.003, -0.6, 0.1), 1e-8},
      {"near the wind centre, above the floor", Vec4(3.0 + 0.0075, 3.0 + 0.0070, 0.3, 0.3), 1e-8},
      {"on the wind centre, below the floor", Vec4(3.0 - 0.005, 3.0 + 0.006, -0.2, -0.7), 1e-8},
  };
}

// |analytic - numeric| <= tol * (1 + max |numeric|): relative where the field is large (1 / r^2
// reaches 1e4 near a centre).
template <class A, class B>
void expect_close(const A& analytic, const B& numeric, double tol, const std::string& what) {
  const double scale = 1.0 + numeric.cwiseAbs().maxCoeff();
  EXPECT_LE((analytic - numeric).cwiseAbs().maxCoeff(), tol * scale)
      << what << "\nanalytic\n" << analytic << "\nnumeric\n" << numeric;
}

TEST(WindFieldJacobian, MatchesCentralDifferencesForBothFrictionLaws) {
  for (FrictionLaw law : {FrictionLaw::kPaper, FrictionLaw::kQuadratic}) {
    const WindField f = paper_field(law);
    for (double phi : {-1.0, 0.7}) {
      for (const Point& pt : points()) {
        const WindJacobian J = wind_accel_jacobian(f, kObstacles, phi, pt.z);
        Mat24 num;
        for (int k = 0; k < 4; ++k) {
          Vec4 dz = Vec4::Zero();
          dz[k] = pt.h;
          num.col(k) = (wind_accel(f, kObstacles, phi, pt.z + dz) - wind_accel(f, kObstacles, phi, pt.z - dz)) /
                       (2 * pt.h);
        }
        const Vec2 num_phi =
            (wind_accel(f, kObstacles, phi + 1e-6, pt.z) - wind_accel(f, kObstacles, phi - 1e-6, pt.z)) / 2e-6;
        const std::string what = pt.what + (law == FrictionLaw::kPaper ? " (paper)" : " (quadratic)");
        expect_close(J.dz, num, 1e-6, what);
        expect_close(J.dphi, num_phi, 1e-7, what + " dphi");
      }
    }
  }
}

TEST(WindFieldJacobian, BelowTheFloorThePositionDerivativeIsTheFlooredFields) {
  // Below the floor r2 is the constant softening, so d F_disperse / d p = I / softening exactly:
  // a hand-worked value the finite differences above cannot tell from a small error.
  WindField f;
  f.center = Vec2(10.0, 10.0);  // far away: circular and central parts are smooth here
  f.w_circular = 0.0;
  f.w_central = 0.0;
  f.w_obstacles = 1.0;
  f.friction = 0.0;
  const std::vector<Rect> obstacles = {Rect{Vec2(2.0, 2.0), Vec2(0.4, 0.4)}};
  const WindJacobian J = wind_accel_jacobian(f, obstacles, 1.0, Vec4(2.004, 1.997, 0.1, 0.1));
  EXPECT_NEAR(J.dz(0, 0), 1.0 / f.softening, 1e-9);
  EXPECT_NEAR(J.dz(1, 1), 1.0 / f.softening, 1e-9);
  EXPECT_NEAR(J.dz(0, 1), 0.0, 1e-9);
  EXPECT_NEAR(J.dz(1, 0), 0.0, 1e-9);
}

TEST(BalloonModelJacobian, SmoothTickMatchesCentralDifferences) {
  const Scene scene = paper_scene();
  for (FrictionLaw law : {FrictionLaw::kPaper, FrictionLaw::kQuadratic}) {
    const BalloonModel g(paper_field(law), make_balloon_map(scene), scene.dt);
    for (double phi : {-1.0, 0.7}) {
      for (const Point& pt : points()) {
        const BalloonStepJacobian J = g.jacobian(pt.z, phi);
        Mat4 num;
        for (int k = 0; k < 4; ++k) {
          Vec4 dz = Vec4::Zero();
          dz[k] = pt.h;
          num.col(k) = (g.step_smooth(pt.z + dz, phi) - g.step_smooth(pt.z - dz, phi)) / (2 * pt.h);
        }
        const Vec4 num_phi = (g.step_smooth(pt.z, phi + 1e-6) - g.step_smooth(pt.z, phi - 1e-6)) / 2e-6;
        expect_close(J.dz, num, 1e-6, pt.what);
        expect_close(J.dphi, num_phi, 1e-7, pt.what + " dphi");
      }
    }
  }
}

TEST(BalloonModelJacobian, FreeFlightJacobianIsTheDoubleIntegratorWithoutWind) {
  // With no field at all, z' = [p + dt v, v]: F = [I, dt I; 0, I], dphi = 0 (hand-worked).
  WindField f = test::still_air();
  const BalloonModel g(f, BalloonMap(), 0.1);
  const BalloonStepJacobian J = g.jacobian(Vec4(1.0, 2.0, 0.3, -0.4), -1.0);
  Mat4 F = Mat4::Identity();
  F(0, 2) = 0.1;
  F(1, 3) = 0.1;
  EXPECT_LE((J.dz - F).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE(J.dphi.cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
}  // namespace bc
