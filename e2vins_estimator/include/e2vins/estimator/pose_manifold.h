// Manifold of a pose parameter block [px py pz qx qy qz qw]: 7 ambient, 6
// tangent [dp, dtheta]; Plus(x, d) = (p + dp, q * Exp(dtheta)).
//
// Convention shared with every factor of this library: the factors write their
// Jacobians with respect to the tangent increment into the first 6 columns of
// the 7-wide ambient Jacobian (last column zero), and PlusJacobian is [I6; 0],
// so that Ceres' product ambient-Jacobian * PlusJacobian is exactly the
// tangent Jacobian without paying for the quaternion chain rule.
#pragma once

#include <ceres/manifold.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace e2vins {

class PoseManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// Helpers to read/write a pose block.
inline Eigen::Map<const Eigen::Vector3d> posePosition(const double* x) {
  return Eigen::Map<const Eigen::Vector3d>(x);
}
inline Eigen::Quaterniond poseRotation(const double* x) {
  return Eigen::Quaterniond(x[6], x[3], x[4], x[5]);
}
inline void writePose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, double* x) {
  x[0] = p.x(); x[1] = p.y(); x[2] = p.z();
  const Eigen::Quaterniond n = q.normalized();
  x[3] = n.x(); x[4] = n.y(); x[5] = n.z(); x[6] = n.w();
}

}  // namespace e2vins
