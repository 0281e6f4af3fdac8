// Stereo reprojection factors: a feature anchored in cam0 of frame i (normalized
// point pt_i, inverse depth lambda) predicted into cam1, whose extrinsic is a
// parameter block of its own. Residual on cam1's normalized plane:
//   r = sqrt_info * (pi(P_c1) - pt_right),
// with the same sqrt_info and robust/weight handling as the mono factors (the
// estimator wraps them in the feature's WeightedLoss, so a feature's weight
// scales its stereo residuals too).
//   StereoReprojectionFactor: cam1 of another frame j. Blocks pose_i[7],
//     pose_j[7], body_T_cam0[7], body_T_cam1[7], inv_depth[1].
//   StereoSameFrameFactor: cam1 of the anchor frame itself; it constrains the
//     depth through the baseline alone. Blocks body_T_cam0[7], body_T_cam1[7],
//     inv_depth[1].
// Pose-like Jacobians follow the tangent convention of pose_manifold.h.
#pragma once

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

namespace e2vins {

class StereoReprojectionFactor : public ceres::SizedCostFunction<2, 7, 7, 7, 7, 1> {
 public:
  StereoReprojectionFactor(const Eigen::Vector3d& pt_i, const Eigen::Vector3d& pt_right_j, double sqrt_info);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d pt_i_, pt_right_j_;
  double sqrt_info_;
};

class StereoSameFrameFactor : public ceres::SizedCostFunction<2, 7, 7, 1> {
 public:
  StereoSameFrameFactor(const Eigen::Vector3d& pt_i, const Eigen::Vector3d& pt_right_i, double sqrt_info);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d pt_i_, pt_right_i_;
  double sqrt_info_;
};

}  // namespace e2vins
