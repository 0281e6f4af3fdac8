// IMU preintegration factor between consecutive window states i and j.
// Parameter blocks: pose_i[7] (p, q xyzw), speedbias_i[9] (v, ba, bg),
// pose_j[7], speedbias_j[9]. 15 residuals [rp, rq, rv, rba, rbg] whitened by
// the square-root information of the preintegration covariance. Pose
// Jacobians follow the tangent convention of pose_manifold.h.
#pragma once

#include <memory>

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

#include "e2vins/estimator/imu_preintegration.h"

namespace e2vins {

class ImuFactor : public ceres::SizedCostFunction<15, 7, 9, 7, 9> {
 public:
  // The preintegration must outlive the factor (the estimator owns it).
  // variance_scale multiplies the preintegration's covariance (the
  // estimator's correction of the stated noise).
  ImuFactor(std::shared_ptr<const ImuPreintegration> preintegration, const Eigen::Vector3d& gravity,
            double variance_scale = 1.0);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const Eigen::Matrix<double, 15, 15>& sqrtInformation() const { return sqrt_info_; }

 private:
  std::shared_ptr<const ImuPreintegration> pre_;
  Eigen::Vector3d gravity_;
  Eigen::Matrix<double, 15, 15> sqrt_info_;
};

}  // namespace e2vins
