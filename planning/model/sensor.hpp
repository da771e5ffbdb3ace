#pragma once
// What the robot's sensor measures of the balloon (the scene's observation.measures), and why a tick
// may have no observation at all (observation.dropout and observation.occlusion).
namespace bc {

enum class Measurement {
  kState,     // the paper's: position and velocity, o = z + noise
  kPosition,  // position only: o = [x, y] + noise; the velocities are not observed (NaN in o)
};

// Why the sensor gave nothing at a tick.
enum class ObservationLoss {
  kNone,       // observed
  kDropout,    // the tick's draw of the dropout stream fell below observation.dropout
  kOcclusion,  // an obstacle stood between the base's centre and the balloon's
};

// The word for a loss in logs and on the HUD: "dropout", "occlusion" ("" for kNone).
inline const char* observation_loss_name(ObservationLoss loss) {
  switch (loss) {
    case ObservationLoss::kDropout: return "dropout";
    case ObservationLoss::kOcclusion: return "occlusion";
    case ObservationLoss::kNone: break;
  }
  return "";
}

}  // namespace bc
