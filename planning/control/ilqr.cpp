#include "planning/control/ilqr.hpp"

namespace bc {

const char* to_string(IlqrStatus status) {
  switch (status) {
    case IlqrStatus::kConverged: return "converged";
    case IlqrStatus::kIterationLimit: return "iteration limit";
    case IlqrStatus::kTimeLimit: return "time limit";
    case IlqrStatus::kFailed: return "failed";
  }
  return "unknown";
}

// The shipped robots' solvers, compiled once (ilqr.hpp declares them extern).
template class Ilqr<HolonomicArm>;
template class Ilqr<DifferentialArm>;

}  // namespace bc
