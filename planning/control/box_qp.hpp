#pragma once
// The box-constrained QP at each node of the control-limited backward pass (Tassa, Mansard and
// Todorov, "Control-Limited Differential Dynamic Programming", ICRA 2014, Algorithm 1):
//   min_x 0.5 x^T H x + g^T x   s.t.  lower <= x <= upper
// solved by a projected Newton method: Newton steps on the free dimensions, a projected Armijo line
// search, and the clamped set recomputed from the gradient at every iteration. Fixed size 4 (the
// robot's command): the free-subspace inverse comes from a 4x4 Cholesky of H with the clamped rows
// and columns replaced by the identity, written out so that nothing is allocated, no dynamic sizes
// appear and the whole solve stays in registers.
#include "planning/model/types.hpp"

namespace bc {

struct BoxQpSettings {
  int max_iterations = 100;           // projected Newton iterations
  double min_gradient = 1.0e-10;      // stop when the free gradient's norm is below, units of g
  double min_relative_improvement = 1.0e-12;  // stop when the objective improves by less, relative
  double step_decrease = 0.6;         // line-search step factor
  double min_step = 1.0e-22;          // line search gives up below this step
  double armijo = 0.1;                // sufficient-decrease fraction of the line search
};

enum class BoxQpStatus {
  kConverged,           // free gradient small, or all dimensions clamped, or no more improvement
  kIterationLimit,
  kLineSearchFailed,    // no step decreased the objective; x is still feasible
  kNotPositiveDefinite, // H restricted to the free dimensions is not positive definite
};

struct BoxQpResult {
  BoxQpStatus status = BoxQpStatus::kConverged;
  Vec4 x = Vec4::Zero();
  // free[i] is 1 if dimension i is not clamped at the solution (at a bound with the gradient
  // pushing outwards), 0 if clamped.
  Eigen::Matrix<double, 4, 1> free = Eigen::Matrix<double, 4, 1>::Ones();
  // H_ff^{-1} padded with zeros on the clamped rows and columns, for the feedback gain
  // K = -H_ff^{-1} Q_ux,f. Valid unless status is kNotPositiveDefinite.
  Mat4 free_inverse = Mat4::Zero();
  int iterations = 0;
  bool ok() const { return status != BoxQpStatus::kNotPositiveDefinite; }
};

// The inverse of a symmetric positive definite 4x4 matrix by Cholesky; false (out untouched) if a
// pivot is not positive.
bool cholesky_inverse(const Mat4& H, Mat4& out);

// x0 is the warm start (clamped to the box first). lower <= upper per dimension.
void solve_box_qp(const Mat4& H, const Vec4& g, const Vec4& lower, const Vec4& upper, const Vec4& x0,
                  const BoxQpSettings& settings, BoxQpResult& out);

}  // namespace bc
