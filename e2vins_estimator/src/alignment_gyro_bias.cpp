// Gyroscope bias from visual vs preintegrated relative rotations.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "e2vins/estimator/alignment.h"

namespace e2vins {

bool solveGyroBias(const std::vector<Eigen::Quaterniond>& q_sb,
                   const std::vector<std::shared_ptr<ImuPreintegration>>& preintegrations,
                   Eigen::Vector3d* gyro_bias, std::string* reason) {
  if (q_sb.size() < 2 || preintegrations.size() != q_sb.size()) {
    *reason = "gyro bias: need >= 2 rotations and one preintegration per frame";
    return false;
  }
  // Per pair: dq_imu * Exp(J (bg - bg_lin)) = dq_visual, linearized:
  //   J bg = 2 vec(dq_imu^-1 dq_visual) + J bg_lin.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t k = 1; k < q_sb.size(); ++k) {
    const ImuPreintegration& pre = *preintegrations[k];
    const Eigen::Matrix3d J = pre.jacobian().block<3, 3>(kQ, kBg);
    Eigen::Quaterniond mismatch = pre.deltaQ().inverse() * (q_sb[k - 1].inverse() * q_sb[k]);
    if (mismatch.w() < 0) mismatch.coeffs() *= -1.0;  // shortest rotation
    const Eigen::Vector3d r = 2.0 * mismatch.vec() + J * pre.linearizedBg();
    A += J.transpose() * J;
    b += J.transpose() * r;
  }
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(A).eigenvalues()(0);
  if (!(smallest > 1e-12)) {
    *reason = "gyro bias: degenerate system (preintegration Jacobian is zero)";
    return false;
  }
  *gyro_bias = A.ldlt().solve(b);
  if (!gyro_bias->allFinite()) {
    *reason = "gyro bias: non-finite solution";
    return false;
  }
  return true;
}

}  // namespace e2vins
