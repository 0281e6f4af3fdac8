// Prior on the biases of the oldest window frame until a marginalization
// prior carries that information: with little rotation, a tilted gravity and
// an accelerometer bias explain the same measurements, so without it the
// solver trades degrees of tilt for bias.
#pragma once

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

namespace e2vins {

// Residual [(ba - ba0) / sigma_acc, (bg - bg0) / sigma_gyr] on a speedbias
// block [v, ba, bg].
class BiasPriorFactor : public ceres::SizedCostFunction<6, 9> {
 public:
  static constexpr double kAccSigma = 0.1;    // m/s^2, around zero
  static constexpr double kGyroSigma = 0.01;  // rad/s, around the alignment's estimate

  BiasPriorFactor(const Eigen::Vector3d& ba0, const Eigen::Vector3d& bg0) : ba0_(ba0), bg0_(bg0) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d ba0_, bg0_;
};

}  // namespace e2vins
