#include "planning/estimation/covariance_repair.hpp"

namespace bc {

template Eigen::Matrix<double, 4, 4> floor_eigenvalues<4>(const Eigen::Matrix<double, 4, 4>&, double);
template Eigen::Matrix<double, 5, 5> floor_eigenvalues<5>(const Eigen::Matrix<double, 5, 5>&, double);

}  // namespace bc
