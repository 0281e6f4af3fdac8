// Rotation from the SfM frame into the gravity-aligned world frame.
#include <cmath>

#include "e2vins/estimator/alignment.h"

namespace e2vins {

Eigen::Matrix3d gravityAlignedRotation(const Eigen::Vector3d& gravity_s,
                                       const Eigen::Matrix3d& R_sb0) {
  const Eigen::Matrix3d R_tilt =
      Eigen::Quaterniond::FromTwoVectors(gravity_s.normalized(), Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  const Eigen::Matrix3d R_wb0 = R_tilt * R_sb0;
  const double yaw = std::atan2(R_wb0(1, 0), R_wb0(0, 0));
  return Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_tilt;
}

}  // namespace e2vins
