#pragma once
// H = L D L^T of a small symmetric positive definite matrix of fixed size N, without pivoting, and
// the triangular solves on it. The backward pass factors one such matrix a node, and the factor is a
// chain node after node (each node's Quu comes from the next node's value): L D L^T takes no square
// root and one division per pivot, where a Cholesky factor and its inverse took four square roots
// and ten divisions for N = 4 (docs/benchmarks.md).
#include <Eigen/Core>

namespace bc {

template <int N>
struct Ldlt {
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;
  Matrix L = Matrix::Identity();  // unit lower triangular; only the strict lower triangle is read
  Vector d = Vector::Ones();      // D
  Vector inv_d = Vector::Ones();  // 1 / D

  // Reads the lower triangle of H. False if a pivot is not positive (NaN included): H is not
  // positive definite, or too near singular to tell. The factor is then not to be used.
  bool factor(const Matrix& H) {
    if constexpr (N == 4) return factor4(H);
    for (int j = 0; j < N; ++j) {
      Vector v = Vector::Zero();  // v_k = L(j, k) D_k, k < j
      double dj = H(j, j);
      for (int k = 0; k < j; ++k) {
        v[k] = L(j, k) * d[k];
        dj -= L(j, k) * v[k];
      }
      if (!(dj > 0.0)) return false;
      d[j] = dj;
      inv_d[j] = 1.0 / dj;
      for (int i = j + 1; i < N; ++i) {
        double s = H(i, j);
        for (int k = 0; k < j; ++k) s -= L(i, k) * v[k];
        L(i, j) = s * inv_d[j];
      }
    }
    return true;
  }

  // The solves act on the rows of a right-hand side B (N x M), which is passed as its transpose
  // Bt (M x N, column i being row i of B): each step is then one operation on a contiguous column.
  // Bt <- (L^{-1} B)^T.
  template <class Derived>
  void forward(Eigen::MatrixBase<Derived>& bt) const {
    for (int i = 1; i < N; ++i) {
      for (int k = 0; k < i; ++k) bt.col(i) -= L(i, k) * bt.col(k);
    }
  }
  // Bt <- (D^{-1} B)^T.
  template <class Derived>
  void scale(Eigen::MatrixBase<Derived>& bt) const {
    for (int i = 0; i < N; ++i) bt.col(i) *= inv_d[i];
  }
  // Bt <- (L^{-T} B)^T.
  template <class Derived>
  void backward(Eigen::MatrixBase<Derived>& bt) const {
    for (int i = N - 2; i >= 0; --i) {
      for (int k = i + 1; k < N; ++k) bt.col(i) -= L(k, i) * bt.col(k);
    }
  }

  // H^{-1} b.
  Vector solve(const Vector& b) const {
    Eigen::Matrix<double, 1, N> bt = b.transpose();
    forward(bt);
    scale(bt);
    backward(bt);
    return bt.transpose();
  }
  // H^{-1}, for checks and callers outside the solver (which never forms it).
  Matrix inverse() const {
    Matrix it = Matrix::Identity();  // symmetric: its transpose is itself
    forward(it);
    scale(it);
    backward(it);
    return it.transpose();
  }

 private:
  // N = 4 (the paper's robot) on named scalars, the same operations in the same order as the loops:
  // the compiler keeps them in registers instead of storing each into the factor and reading it
  // back on the chain.
  bool factor4(const Matrix& H) {
    const double d0 = H(0, 0);
    if (!(d0 > 0.0)) return false;
    const double e0 = 1.0 / d0;
    const double l10 = H(1, 0) * e0, l20 = H(2, 0) * e0, l30 = H(3, 0) * e0;
    const double v10 = l10 * d0;
    double d1 = H(1, 1);
    d1 -= l10 * v10;
    if (!(d1 > 0.0)) return false;
    const double e1 = 1.0 / d1;
    double s21 = H(2, 1);
    s21 -= l20 * v10;
    double s31 = H(3, 1);
    s31 -= l30 * v10;
    const double l21 = s21 * e1, l31 = s31 * e1;
    const double v20 = l20 * d0, v21 = l21 * d1;
    double d2 = H(2, 2);
    d2 -= l20 * v20;
    d2 -= l21 * v21;
    if (!(d2 > 0.0)) return false;
    const double e2 = 1.0 / d2;
    double s32 = H(3, 2);
    s32 -= l30 * v20;
    s32 -= l31 * v21;
    const double l32 = s32 * e2;
    const double v30 = l30 * d0, v31 = l31 * d1, v32 = l32 * d2;
    double d3 = H(3, 3);
    d3 -= l30 * v30;
    d3 -= l31 * v31;
    d3 -= l32 * v32;
    if (!(d3 > 0.0)) return false;
    L(1, 0) = l10;
    L(2, 0) = l20;
    L(3, 0) = l30;
    L(2, 1) = l21;
    L(3, 1) = l31;
    L(3, 2) = l32;
    d << d0, d1, d2, d3;
    inv_d << e0, e1, e2, 1.0 / d3;
    return true;
  }
};

}  // namespace bc
