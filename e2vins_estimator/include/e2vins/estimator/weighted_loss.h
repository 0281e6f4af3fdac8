// A robust kernel scaled by a feature's dynamicity weight squared:
//   rho_w(s) = w^2 rho(s),
// the visual term of the dynamicity-adaptive objective. The
// weight is read through a pointer at every evaluation, so the estimator can
// update it between solves without rebuilding the problem.
#pragma once

#include <algorithm>

#include <ceres/loss_function.h>

namespace e2vins {

class WeightedLoss : public ceres::LossFunction {
 public:
  // base may be null (squared loss); neither pointer is owned.
  WeightedLoss(const ceres::LossFunction* base, const double* weight)
      : base_(base), weight_(weight) {}

  void Evaluate(double s, double rho[3]) const override {
    if (base_) {
      base_->Evaluate(s, rho);
    } else {
      rho[0] = s;
      rho[1] = 1.0;
      rho[2] = 0.0;
    }
    // A tiny floor keeps rho' > 0, which Ceres' residual correction divides by.
    const double w = std::max(*weight_, 1e-4);
    const double w2 = w * w;
    rho[0] *= w2;
    rho[1] *= w2;
    rho[2] *= w2;
  }

 private:
  const ceres::LossFunction* base_;
  const double* weight_;
};

}  // namespace e2vins
