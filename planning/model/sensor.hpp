#pragma once
// What the robot's sensor measures of the balloon (the scene's observation.measures).
namespace bc {

enum class Measurement {
  kState,     // the paper's: position and velocity, o = z + noise
  kPosition,  // position only: o = [x, y] + noise; the velocities are not observed (NaN in o)
};

}  // namespace bc
