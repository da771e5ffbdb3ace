#pragma once
// Cold-start guesses for the arm robots' iLQR solves, which need no solve: a reach guess that brings
// the end effector to the goal, with variants for the multi-start (ilqr.hpp's solve_multistart), and
// a braking plan.
#include <vector>

#include "planning/model/differential_arm.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/model/types.hpp"

namespace bc {

// Settings of the multi-start: besides the given guess, a straight reach guess and `detours`
// variants (reach_guess with offsets +d, -d, +2d, ...), each solved for at most candidate_iterations;
// the cheapest is then solved to convergence.
struct MultiStartSettings {
  int candidate_iterations = 10;  // iteration cap of each candidate's short solve
  bool straight = true;           // also try reach_guess with no detour
  int detours = 2;                // 0..8: reach guesses with offsets +d, -d, +2d, -2d, ...
  double detour_offset = 0.8;     // d, m: sideways distance of a detour at mid-horizon
};

// The number of candidate guesses of the multi-start, and the offset of candidate i (0..count-1):
// 0 for the straight guess, then +d, -d, +2d, -2d, ...
int multistart_candidates(const MultiStartSettings& m);
double multistart_offset(const MultiStartSettings& m, int candidate);

// The holonomic robot: the minimum-energy controls (per axis, in closed form) that bring the joints
// to rest and move the base, to rest, to where the end effector meets the goal with the arm as it
// will then be, p_R = goal - (FK_E - p_R); with offset != 0 the base also passes `offset` m to the
// left of the straight line (negative: right) at mid-horizon, a detour around whatever stands on
// that line. Clamped to the robot's limits, so a short horizon may fall short. Writes `horizon`
// controls into out (no allocation if its capacity suffices).
void reach_guess(const RobotParams& robot, const Vec8& x0, const Vec2& goal, int horizon, double dt, double offset,
                 std::vector<Vec4>& out);
void reach_guess(const HolonomicArm& robot, const Vec8& x0, const Vec2& goal, int horizon, double offset,
                 std::vector<Vec4>& out);

// The differential robot: the joints to rest as above, or, with extension > 0, to rest at the
// configuration that holds the end effector `extension` m straight ahead of the base (the planners
// pass the cost's bound on the extension at T, ArmCostSettings::reach_max: a guess that ends with the
// arm folded puts the base where the balloon will be); the base first turns to the heading from
// which driving straight ends with the end effector on the goal, in place (braking to rest while it
// turns, in the shortest minimum-energy time within half the turning limit, at most half the
// horizon), then drives there and stops, each axis minimum-energy. From rest it ends on the goal;
// a base moving at x0 misses it by the part of its braking travel across the new heading. offset 0
// turns the short way; offset > 0 turns left (counter-clockwise), offset < 0 right, whichever way
// that is: the multi-start's "turn left or right first".
void reach_guess(const DifferentialArm& robot, const DifferentialArm::State& x0, const Vec2& goal, int horizon,
                 double offset, std::vector<Vec4>& out, double extension = 0.0);

// The controls that stop the robot from x as fast as the limits allow: per axis the largest
// deceleration, until its rate is zero (both robots' rates are the last kControls entries of the
// state, one per control). Writes `horizon` controls into out.
template <class Robot>
void brake_plan(const Robot& robot, const typename Robot::State& x, int horizon,
                std::vector<typename Robot::Control>& out) {
  using Control = typename Robot::Control;
  Control v = x.template tail<Robot::kControls>();
  out.assign(static_cast<std::size_t>(horizon), Control::Zero());
  for (Control& u : out) {
    u = robot.clamp(-v / robot.dt());
    v += u * robot.dt();
  }
}

}  // namespace bc
