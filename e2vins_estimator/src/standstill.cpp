#include "e2vins/estimator/standstill.h"

#include <algorithm>
#include <cmath>

namespace e2vins {

bool isStandstill(const ImuPreintegration& interval, const Eigen::Vector3d& gyro_bias,
                  const std::vector<double>& track_speed_px_per_s, const StandstillOptions& options) {
  const int tracks = static_cast<int>(track_speed_px_per_s.size());
  if (tracks < options.min_tracks || interval.samples().size() < 2) return false;
  const int still = static_cast<int>(std::count_if(track_speed_px_per_s.begin(), track_speed_px_per_s.end(),
                                                   [&](double v) { return v < options.still_px_per_s; }));
  if (still < options.min_still_share * tracks) return false;
  // The mean rate, not the mean of its norm: white gyro noise averages out.
  Eigen::Vector3d rate = Eigen::Vector3d::Zero();
  for (const ImuSample& s : interval.samples()) rate += s.gyr - gyro_bias;
  rate /= static_cast<double>(interval.samples().size());
  return rate.norm() < options.max_gyro_rate;
}

bool ZeroVelocityFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  for (int i = 0; i < 3; ++i) residuals[i] = parameters[0][i] * inv_sigma_;
  if (jacobians && jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> J(jacobians[0]);
    J.setZero();
    J.block<3, 3>(0, 0).diagonal().setConstant(inv_sigma_);
  }
  return true;
}

}  // namespace e2vins
