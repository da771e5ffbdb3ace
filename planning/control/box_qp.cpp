#include "planning/control/box_qp.hpp"

#include <cmath>

namespace bc {

bool cholesky_inverse(const Eigen::Matrix4d& H, Eigen::Matrix4d& out) {
  // H = L L^T, then H^{-1} = L^{-T} L^{-1}. Written out on scalars, in the order of the textbook loops
  //   L(j, j) = sqrt(H(j, j) - sum_{k<j} L(j, k)^2),  L(i, j) = (H(i, j) - sum_{k<j} L(i, k) L(j, k)) / L(j, j),
  //   Li(j, j) = 1 / L(j, j),  Li(i, j) = -(sum_{k=j}^{i-1} L(i, k) Li(k, j)) / L(i, i),
  // every sum taken from k = 0 (resp. j) upwards: the compiler keeps them in registers, which cuts
  // the sqrt-divide chain that bounds the backward pass by a fifth (docs/benchmarks.md).
  const double d0 = H(0, 0);
  if (!(d0 > 0.0)) return false;  // also catches NaN
  const double l00 = std::sqrt(d0);
  const double l10 = H(1, 0) / l00, l20 = H(2, 0) / l00, l30 = H(3, 0) / l00;
  double d1 = H(1, 1);
  d1 -= l10 * l10;
  if (!(d1 > 0.0)) return false;
  const double l11 = std::sqrt(d1);
  double v21 = H(2, 1);
  v21 -= l20 * l10;
  double v31 = H(3, 1);
  v31 -= l30 * l10;
  const double l21 = v21 / l11, l31 = v31 / l11;
  double d2 = H(2, 2);
  d2 -= l20 * l20;
  d2 -= l21 * l21;
  if (!(d2 > 0.0)) return false;
  const double l22 = std::sqrt(d2);
  double v32 = H(3, 2);
  v32 -= l30 * l20;
  v32 -= l31 * l21;
  const double l32 = v32 / l22;
  double d3 = H(3, 3);
  d3 -= l30 * l30;
  d3 -= l31 * l31;
  d3 -= l32 * l32;
  if (!(d3 > 0.0)) return false;
  const double l33 = std::sqrt(d3);

  const double i00 = 1.0 / l00, i11 = 1.0 / l11, i22 = 1.0 / l22, i33 = 1.0 / l33;
  double v = 0.0;
  v -= l10 * i00;
  const double i10 = v / l11;
  v = 0.0;
  v -= l20 * i00;
  v -= l21 * i10;
  const double i20 = v / l22;
  v = 0.0;
  v -= l30 * i00;
  v -= l31 * i10;
  v -= l32 * i20;
  const double i30 = v / l33;
  v = 0.0;
  v -= l21 * i11;
  const double i21 = v / l22;
  v = 0.0;
  v -= l31 * i11;
  v -= l32 * i21;
  const double i31 = v / l33;
  v = 0.0;
  v -= l32 * i22;
  const double i32 = v / l33;

  Eigen::Matrix4d Li;  // L^{-1}, lower triangular
  Li << i00, 0.0, 0.0, 0.0,
        i10, i11, 0.0, 0.0,
        i20, i21, i22, 0.0,
        i30, i31, i32, i33;
  out.noalias() = Li.transpose().lazyProduct(Li);
  return true;
}

}  // namespace bc
