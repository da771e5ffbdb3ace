#include "planning/model/holonomic_arm.hpp"

#include <algorithm>
#include <cmath>

namespace bc {

EndEffectorHessians<HolonomicArm::kConfig> HolonomicArm::end_effector_hessians(const State& x) const {
  const EndEffectorHessian h = end_effector_hessian(params_, x);
  EndEffectorHessians<kConfig> out;
  for (int k = 0; k < 2; ++k) {
    out.h[static_cast<std::size_t>(k)].setZero();
    out.h[static_cast<std::size_t>(k)].block<2, 2>(rx::kTheta1, rx::kTheta1) = h.h[k];
  }
  return out;
}

ArmLinks<HolonomicArm::kConfig> HolonomicArm::arm_links(const State& x) const {
  const double t1 = x[rx::kTheta1], t12 = x[rx::kTheta1] + x[rx::kTheta2];
  const Vec2 dir1(std::cos(t1), std::sin(t1)), dir12(std::cos(t12), std::sin(t12));
  const Vec2 perp1(-dir1.y(), dir1.x()), perp12(-dir12.y(), dir12.x());
  const double l2 = std::max(params_.links[1] - params_.gripper, 0.0);
  ArmLinks<kConfig> a;
  a.base = x.head<2>();
  a.elbow = a.base + params_.links[0] * dir1;
  a.hand = a.elbow + l2 * dir12;
  a.J_base.leftCols<2>().setIdentity();
  a.J_elbow = a.J_base;
  a.J_elbow.col(rx::kTheta1) = params_.links[0] * perp1;
  a.J_hand = a.J_elbow;
  a.J_hand.col(rx::kTheta1) += l2 * perp12;
  a.J_hand.col(rx::kTheta2) = l2 * perp12;
  return a;
}

}  // namespace bc
