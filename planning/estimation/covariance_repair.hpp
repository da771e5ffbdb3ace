#pragma once
// The EKF's covariance repair (ekf.hpp): a symmetric matrix with its eigenvalues floored. A file of
// its own because Eigen's fixed-size symmetric eigensolver is the costliest code of the library to
// compile: instantiated and inlined into the filter's functions it made ekf.cpp take 40 s of g++ -O3
// (16 s without it, 9 s for this file). The balloon filter's two sizes are compiled once, in
// covariance_repair.cpp, and the files that include the filter skip them (extern template); other
// sizes are instantiated where they are used.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace bc {

// S = V diag(lambda) V^T (S symmetric) -> V diag(max(lambda, floor)) V^T.
template <int N>
Eigen::Matrix<double, N, N> floor_eigenvalues(const Eigen::Matrix<double, N, N>& S, double floor) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(S);
  const Eigen::Matrix<double, N, 1> lambda = eig.eigenvalues().cwiseMax(floor);
  return eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
}

extern template Eigen::Matrix<double, 4, 4> floor_eigenvalues<4>(const Eigen::Matrix<double, 4, 4>&, double);
extern template Eigen::Matrix<double, 5, 5> floor_eigenvalues<5>(const Eigen::Matrix<double, 5, 5>&, double);

}  // namespace bc
