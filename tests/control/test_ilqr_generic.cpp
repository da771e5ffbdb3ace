// The iLQR solver as a generic one: a dynamics and cost of the test's own with sizes unlike any
// robot's (against the finite-horizon Riccati solution), the generic dynamics expansion against the
// double integrator's fast path, the nonlinear differential-drive base reaching a goal behind it
// without ever moving sideways (its solves allocate nothing: test_ilqr_alloc.cpp).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "planning/control/arm_cost.hpp"
#include "planning/control/ilqr.hpp"
#include "planning/control/reach_guess.hpp"
#include "planning/model/differential_arm.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/model/rng.hpp"

namespace bc {
namespace {

// ---------------------------------------------------------------------------------------------
// (a) A linear-quadratic problem of 3 states and 2 controls.

struct Linear3x2 {
  static constexpr int kStates = 3;
  static constexpr int kControls = 2;
  using State = Eigen::Vector3d;
  using Control = Eigen::Vector2d;
  using StateMatrix = Eigen::Matrix3d;
  using ControlMatrix = Eigen::Matrix2d;
  using ControlJacobian = Eigen::Matrix<double, 3, 2>;

  StateMatrix A;
  ControlJacobian B;

  State step(const State& x, const Control& u) const { return A * x + B * u; }
  void derivatives(const State&, const Control&, StateMatrix& a, ControlJacobian& b) const {
    a = A;
    b = B;
  }
};

// x^T Q x + u^T R u, the running cost.
class Quadratic final : public CostTerm<Linear3x2> {
 public:
  Quadratic(const Eigen::Matrix3d& Q, const Eigen::Matrix2d& R) : Q_(Q), R_(R) {}
  double value(int, const State& x, const Control* u) const override {
    return x.dot(Q_ * x) + (u ? u->dot(R_ * *u) : 0.0);
  }
  void add_derivatives(int, const State& x, const Control* u, Expansion<Linear3x2>& q) const override {
    q.Qx += 2.0 * Q_ * x;
    q.Qxx += 2.0 * Q_;
    if (u) {
      q.Qu += 2.0 * R_ * *u;
      q.Quu += 2.0 * R_;
    }
  }

 private:
  Eigen::Matrix3d Q_;
  Eigen::Matrix2d R_;
};

TEST(IlqrGeneric, LinearQuadraticProblemOfItsOwnSizesConvergesInOneStepToRiccati) {
  Linear3x2 f;
  f.A << 1.0, 0.1, 0.0,
         0.0, 1.0, 0.1,
         0.05, -0.1, 1.02;  // unstable: the uncontrolled state grows
  f.B << 0.0, 0.005,
         0.1, 0.0,
         0.02, 0.1;
  Eigen::Matrix3d Q;
  Q << 1.0, 0.1, 0.0,
       0.1, 0.5, 0.05,
       0.0, 0.05, 0.2;
  Eigen::Matrix2d R;
  R << 0.1, 0.02,
       0.02, 0.3;
  const Eigen::Matrix3d Qf = Eigen::Vector3d(10.0, 5.0, 2.0).asDiagonal();
  const Quadratic running(Q, R);
  const StateQuadratic<Linear3x2> terminal(Qf, Eigen::Vector3d::Zero());

  Problem<Linear3x2> problem{f, {}, Eigen::Vector2d::Constant(-1e3), Eigen::Vector2d::Constant(1e3)};
  problem.cost.running = {&running};
  problem.cost.terminal = {&terminal};
  constexpr int N = 30;
  Ilqr<Linear3x2> solver(problem, IlqrSettings{}, N);
  const Eigen::Vector3d x0(1.0, -0.5, 0.3);
  const IlqrResult& r = solver.solve(x0, N, {});

  // The finite-horizon Riccati recursion for sum x^T Q x + u^T R u + x_N^T Qf x_N:
  // P_N = Qf, K_t = (R + B^T P B)^{-1} B^T P A, P_t = Q + A^T P (A - B K_t); u_t = -K_t x_t, J* = x0^T P_0 x0.
  std::vector<Eigen::Matrix<double, 2, 3>> K(N);
  Eigen::Matrix3d P = Qf;
  for (int t = N - 1; t >= 0; --t) {
    K[t] = (R + f.B.transpose() * P * f.B).ldlt().solve(f.B.transpose() * P * f.A);
    P = Q + f.A.transpose() * P * (f.A - f.B * K[t]);
  }
  const double J_star = x0.dot(P * x0);

  ASSERT_TRUE(r.converged) << to_string(r.status);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_NEAR(r.cost, J_star, 1e-9 * J_star);
  EXPECT_GT(r.initial_cost, 2.0 * J_star);  // the zero guess was far from it
  Eigen::Vector3d x = x0;
  ASSERT_EQ(solver.controls().size(), static_cast<std::size_t>(N));
  for (int t = 0; t < N; ++t) {
    const Eigen::Vector2d u = -K[t] * x;
    EXPECT_LT((solver.controls()[t] - u).cwiseAbs().maxCoeff(), 1e-9) << "tick " << t;
    EXPECT_LT((solver.states()[t] - x).cwiseAbs().maxCoeff(), 1e-9) << "tick " << t;
    // The feedback law of the last pass is Riccati's gain.
    EXPECT_LT((solver.gains()[t] + K[t]).cwiseAbs().maxCoeff(), 1e-8) << "tick " << t;
    x = f.A * x + f.B * u;
  }
}

// ---------------------------------------------------------------------------------------------
// (b) The generic expansion against the double integrator's fast path.

// The paper's robot under another name: DynamicsExpansion has no specialisation for it, so the
// primary template (forming A and B) runs on the same dynamics.
struct HolonomicByTheGenericPath : HolonomicArm {
  using HolonomicArm::HolonomicArm;
};

template <class M>
double relative_difference(const M& a, const M& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

TEST(IlqrGeneric, GenericDynamicsExpansionEqualsTheDoubleIntegratorFastPath) {
  Rng rng(8);
  const RobotParams params;
  int rounded_otherwise = 0;  // expansions whose Qxx differs from the generic one in some bit
  for (double dt : {0.1, 0.05, 0.2}) {
    const HolonomicArm fast(params, dt);
    const HolonomicByTheGenericPath generic(params, dt);
    for (int trial = 0; trial < 50; ++trial) {
      Vec8 x, Vx;
      Vec4 u;
      Mat8 M;
      for (int i = 0; i < 8; ++i) {
        x[i] = rng.uniform(-3.0, 3.0);
        Vx[i] = rng.uniform(-10.0, 10.0);
        for (int j = 0; j < 8; ++j) M(i, j) = rng.uniform(-5.0, 5.0);
      }
      for (int i = 0; i < 4; ++i) u[i] = rng.uniform(-2.0, 2.0);
      // The solver's V_xx is symmetric; the fast path must not rely on it either way.
      for (const Mat8& Vxx : {Mat8(M * M.transpose()), M}) {
        Expansion<HolonomicArm> a;
        Expansion<HolonomicByTheGenericPath> b;
        a.set_zero();
        b.set_zero();
        DynamicsExpansion<HolonomicArm>::apply(fast, x, u, Vx, Vxx, a);
        DynamicsExpansion<HolonomicByTheGenericPath>::apply(generic, x, u, Vx, Vxx, b);
        const std::string where = "dt " + std::to_string(dt) + ", trial " + std::to_string(trial);
        EXPECT_LE(relative_difference(a.Qx, b.Qx), 1e-12) << where;
        EXPECT_LE(relative_difference(a.Qu, b.Qu), 1e-12) << where;
        EXPECT_LE(relative_difference(a.Qxx, b.Qxx), 1e-12) << where;
        EXPECT_LE(relative_difference(a.Qux, b.Qux), 1e-12) << where;
        EXPECT_LE(relative_difference(a.Quu, b.Quu), 1e-12) << where;
        // And the generic one is A^T V A etc. with the model's A and B.
        const Mat8 A = robot_A(dt);
        const Mat84 B = robot_B(dt);
        EXPECT_LE(relative_difference(b.Quu, Mat4(B.transpose() * Vxx * B)), 1e-12) << where;
        EXPECT_LE(relative_difference(b.Qxx, Mat8(A.transpose() * Vxx * A)), 1e-12) << where;
        if (std::memcmp(a.Qxx.data(), b.Qxx.data(), sizeof(double) * 64) != 0) ++rounded_otherwise;
      }
    }
  }
  // Two different codes ran (the specialisation is seen here): they round differently.
  EXPECT_GT(rounded_otherwise, 0);
}

// ---------------------------------------------------------------------------------------------
// (c) The differential-drive base: nonlinear, nonholonomic.

TEST(IlqrGeneric, DifferentialBaseReachesAGoalBehindItWithoutMovingSideways) {
  RobotParams p;
  p.drive = Drive::kDifferential;
  p.base = Vec2(3.0, 3.0);
  p.heading = 0.0;  // facing +x
  const DifferentialArm robot(p, 0.1);
  const DifferentialArm::State x0 = robot.start_state();
  const Vec2 goal = p.base + Vec2(-1.5, 0.0);  // behind it, beyond the arm's 1 m reach
  const ControlEffort<DifferentialArm> effort(1e-3);
  EndEffectorGoal<DifferentialArm> reach(robot, 100.0, HessianKind::kGaussNewton);
  reach.set_goal(goal);
  const Vec4 limit = robot.control_limit();
  Problem<DifferentialArm> problem{robot, {}, -limit, limit};
  problem.cost.running = {&effort};
  problem.cost.terminal = {&reach};
  constexpr int N = 40;
  Ilqr<DifferentialArm> solver(problem, IlqrSettings{}, N);
  const IlqrResult& r = solver.solve(x0, N, {});
  ASSERT_FALSE(r.failed);

  // The plan rolled out through the model's own step, tick by tick.
  DifferentialArm::State x = x0;
  double largest_lateral = 0.0;
  for (int t = 0; t < N; ++t) {
    const Vec4& u = solver.controls()[t];
    for (int i = 0; i < 4; ++i) {
      EXPECT_LE(std::abs(u[i]), limit[i]) << "tick " << t << ", control " << i;
    }
    const DifferentialArm::State next = robot.step(x, u);
    // The base's displacement over the tick across the heading at mid-tick.
    const double psi_mid = 0.5 * (x[dx::kHeading] + next[dx::kHeading]);
    const Vec2 d = next.head<2>() - x.head<2>();
    const double lateral = (-std::sin(psi_mid) * d.x() + std::cos(psi_mid) * d.y()) / robot.dt();
    largest_lateral = std::max(largest_lateral, std::abs(lateral));
    x = next;
  }
  EXPECT_LT(largest_lateral, 1e-9) << "m/s";
  EXPECT_LT((robot.end_effector(x) - goal).norm(), 0.02)
      << "end effector at " << robot.end_effector(x).transpose() << ", goal " << goal.transpose();
  EXPECT_GT((x.head<2>() - x0.head<2>()).norm(), 0.45);  // the base had to move: the arm reaches 1 m
}

}  // namespace
}  // namespace bc
