#pragma once
// The solver's fast path for the paper's robot: its dynamics are the double integrator
// A = [I, dt I; 0, I], B = [dt^2 I; dt I] = A [0; dt I], so B^T V B, B^T V A and A^T V A are sums of
// scaled 4x4 blocks of V, with no 8x8 products (a third of the backward pass's time otherwise).
#include "planning/control/problem.hpp"
#include "planning/model/holonomic_arm.hpp"

namespace bc {

template <>
struct DynamicsExpansion<HolonomicArm> {
  static void apply(const HolonomicArm& f, const Vec8&, const Vec4&, const Vec8& Vx, const Mat8& Vxx,
                    Expansion<HolonomicArm>& q) {
    const double dt = f.dt(), dt2 = dt * dt;
    // A^T Vx = [v1; dt v1 + v2]; B^T Vx = dt (dt v1 + v2).
    const Vec4 w = dt * Vx.head<4>() + Vx.tail<4>();
    q.Qx.head<4>() = Vx.head<4>();
    q.Qx.tail<4>() = w;
    q.Qu = dt * w;
    // A^T V A = [P11, dt P11 + P12; dt P11 + P21, dt^2 P11 + dt (P12 + P21) + P22];
    // B^T V A = dt * (its bottom block row); B^T V B = dt^2 * (its bottom-right block).
    const auto P11 = Vxx.topLeftCorner<4, 4>();
    const auto P12 = Vxx.topRightCorner<4, 4>();
    const auto P21 = Vxx.bottomLeftCorner<4, 4>();
    const auto P22 = Vxx.bottomRightCorner<4, 4>();
    q.Qxx.topLeftCorner<4, 4>() = P11;
    q.Qxx.topRightCorner<4, 4>() = dt * P11 + P12;
    q.Qxx.bottomLeftCorner<4, 4>() = dt * P11 + P21;
    q.Qxx.bottomRightCorner<4, 4>() = dt2 * P11 + dt * (P12 + P21) + P22;
    q.Qux = dt * q.Qxx.bottomRows<4>();
    q.Quu = dt2 * q.Qxx.bottomRightCorner<4, 4>();
  }
};

}  // namespace bc
