// Inverse-depth reprojection factors. A feature is anchored in the first
// frame i that observed it, at normalized point pt_i with inverse depth
// lambda; its observation pt_j in frame j is predicted through the body poses
// and the camera-body extrinsic. Residual on the normalized (unit) plane:
//   r = w * sqrt_info * (pi(P_cj) - pt_j),   sqrt_info = focal / 1.5 px,
// where w is the feature's dynamicity weight, read through a pointer at every
// evaluation (null = 1) so the estimator can change it between solves. The
// robust kernel is the Ceres loss function given with the residual block.
// Blocks: pose_i[7], pose_j[7], body_T_cam[7] (same layout as a pose),
// inv_depth[1] (+ td[1] for the time-offset variant). Pose-like Jacobians
// follow the tangent convention of pose_manifold.h.
#pragma once

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

namespace e2vins {

struct ReprojectionObservation {
  Eigen::Vector3d pt_i{0, 0, 1}, pt_j{0, 0, 1};   // normalized points, z = 1
  Eigen::Vector2d vel_i{0, 0}, vel_j{0, 0};       // normalized-plane velocity, 1/s
  double td_i = 0.0, td_j = 0.0;                  // td the frames were stamped with
};

class ReprojectionFactor : public ceres::SizedCostFunction<2, 7, 7, 7, 1> {
 public:
  ReprojectionFactor(const Eigen::Vector3d& pt_i, const Eigen::Vector3d& pt_j, double sqrt_info,
                     const double* weight = nullptr);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  ReprojectionObservation obs_;
  double sqrt_info_;
  const double* weight_;
};

// Same with the camera-IMU time offset td: each observation is moved along its
// image velocity to the time of its state, pt(td) = pt - (td - td_frame) vel.
class ReprojectionTdFactor : public ceres::SizedCostFunction<2, 7, 7, 7, 1, 1> {
 public:
  ReprojectionTdFactor(const ReprojectionObservation& obs, double sqrt_info,
                       const double* weight = nullptr);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  ReprojectionObservation obs_;
  double sqrt_info_;
  const double* weight_;
};

}  // namespace e2vins
