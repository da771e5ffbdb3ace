#pragma once
// Fixed-size Eigen types with the paper's names. z = [x, y, vx, vy] is the balloon, x (8) the robot,
// u (4) the robot's command.
#include <Eigen/Core>

namespace bc {

using Vec2 = Eigen::Vector2d;
using Vec4 = Eigen::Vector4d;
using Vec5 = Eigen::Matrix<double, 5, 1>;
using Vec8 = Eigen::Matrix<double, 8, 1>;
using Mat2 = Eigen::Matrix2d;
using Mat4 = Eigen::Matrix4d;
using Mat5 = Eigen::Matrix<double, 5, 5>;
using Mat8 = Eigen::Matrix<double, 8, 8>;
using Mat24 = Eigen::Matrix<double, 2, 4>;
using Mat28 = Eigen::Matrix<double, 2, 8>;
using Mat84 = Eigen::Matrix<double, 8, 4>;

// Named indices into the robot state x = [x_R, y_R, theta1, theta2, vx_R, vy_R, dtheta1, dtheta2].
namespace rx {
constexpr int kBaseX = 0, kBaseY = 1, kTheta1 = 2, kTheta2 = 3;
constexpr int kBaseVx = 4, kBaseVy = 5, kDTheta1 = 6, kDTheta2 = 7;
}  // namespace rx

// An axis-aligned rectangle by centre and full size (m).
struct Rect {
  Vec2 center = Vec2::Zero();
  Vec2 size = Vec2::Zero();
};

}  // namespace bc
