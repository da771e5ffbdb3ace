#pragma once
// What the planners' costs need of a robot that is a mobile base carrying the paper's 2-link planar
// arm, whatever moves the base: the points of its bodies and their Jacobians with respect to the
// robot's configuration q (the position half of its state, kConfig entries). HolonomicArm and
// DifferentialArm fill them; a robot of another shape brings costs of its own (docs/library.md).
#include <array>

#include <Eigen/Core>

#include "planning/model/types.hpp"

namespace bc {

// The base centre, the elbow and where link 2's collision box ends (RobotParams::gripper short of
// the end effector), with d point / d q for each.
template <int NQ>
struct ArmLinks {
  using Jacobian = Eigen::Matrix<double, 2, NQ>;
  Vec2 base = Vec2::Zero(), elbow = Vec2::Zero(), hand = Vec2::Zero();
  Jacobian J_base = Jacobian::Zero(), J_elbow = Jacobian::Zero(), J_hand = Jacobian::Zero();
};

// Second derivatives of the end effector FK_E(q): h[k] is the Hessian of component k.
template <int NQ>
struct EndEffectorHessians {
  std::array<Eigen::Matrix<double, NQ, NQ>, 2> h;
};

}  // namespace bc
