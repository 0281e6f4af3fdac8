#include "e2vins/estimator/bias_prior_factor.h"

#include <Eigen/Core>

namespace e2vins {

bool BiasPriorFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double* sb = parameters[0];
  for (int i = 0; i < 3; ++i) {
    residuals[i] = (sb[3 + i] - ba0_[i]) / kAccSigma;
    residuals[3 + i] = (sb[6 + i] - bg0_[i]) / kGyroSigma;
  }
  if (jacobians && jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, 6, 9, Eigen::RowMajor>> J(jacobians[0]);
    J.setZero();
    for (int i = 0; i < 3; ++i) {
      J(i, 3 + i) = 1.0 / kAccSigma;
      J(3 + i, 6 + i) = 1.0 / kGyroSigma;
    }
  }
  return true;
}

}  // namespace e2vins
