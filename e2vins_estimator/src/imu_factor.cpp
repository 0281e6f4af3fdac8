#include "e2vins/estimator/imu_factor.h"

#include <Eigen/Cholesky>

#include "e2vins/estimator/pose_manifold.h"
#include "e2vins/estimator/so3.h"

namespace e2vins {

ImuFactor::ImuFactor(std::shared_ptr<const ImuPreintegration> preintegration,
                     const Eigen::Vector3d& gravity, double variance_scale)
    : pre_(std::move(preintegration)), gravity_(gravity) {
  // Whitening S with S^T S = P^-1. A tiny floor keeps a degenerate (very
  // short) interval from producing an infinite information.
  Eigen::Matrix<double, 15, 15> cov = variance_scale * pre_->covariance();
  cov.diagonal().array() += 1e-14;
  const Eigen::Matrix<double, 15, 15> info =
      cov.ldlt().solve(Eigen::Matrix<double, 15, 15>::Identity());
  sqrt_info_ = Eigen::LLT<Eigen::Matrix<double, 15, 15>>(0.5 * (info + info.transpose()))
                   .matrixL()
                   .transpose();
}

bool ImuFactor::Evaluate(double const* const* parameters, double* residuals,
                         double** jacobians) const {
  using so3::skew;
  const Eigen::Vector3d pi = posePosition(parameters[0]);
  const Eigen::Quaterniond qi = poseRotation(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> vi(parameters[1]), bai(parameters[1] + 3),
      bgi(parameters[1] + 6);
  const Eigen::Vector3d pj = posePosition(parameters[2]);
  const Eigen::Quaterniond qj = poseRotation(parameters[2]);
  const Eigen::Map<const Eigen::Vector3d> vj(parameters[3]), baj(parameters[3] + 3),
      bgj(parameters[3] + 6);

  Eigen::Map<Eigen::Matrix<double, 15, 1>> r(residuals);
  const Eigen::Matrix<double, 15, 1> raw =
      pre_->residual(pi, qi, vi, bai, bgi, pj, qj, vj, baj, bgj, gravity_);
  r = sqrt_info_ * raw;
  if (!jacobians) return true;

  const double T = pre_->sumDt();
  const Eigen::Matrix<double, 15, 15>& Jpre = pre_->jacobian();
  const Eigen::Matrix3d J_p_ba = Jpre.block<3, 3>(kP, kBa), J_p_bg = Jpre.block<3, 3>(kP, kBg);
  const Eigen::Matrix3d J_q_bg = Jpre.block<3, 3>(kQ, kBg);
  const Eigen::Matrix3d J_v_ba = Jpre.block<3, 3>(kV, kBa), J_v_bg = Jpre.block<3, 3>(kV, kBg);
  const Eigen::Matrix3d Ri = qi.toRotationMatrix(), Rj = qj.toRotationMatrix();
  const Eigen::Matrix3d Ri_T = Ri.transpose();
  const Eigen::Vector3d rq = raw.segment<3>(kQ);
  const Eigen::Matrix3d Jr_inv = so3::rightJacobianInverse(rq);
  // E = dq_corr^-1 Ri^T Rj = Exp(rq).
  const Eigen::Matrix3d E = so3::exp(rq).toRotationMatrix();
  const Eigen::Vector3d dbg_phi = J_q_bg * (bgi - pre_->linearizedBg());

  if (jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, 15, 7, Eigen::RowMajor>> J(jacobians[0]);
    J.setZero();
    J.block<3, 3>(kP, 0) = -Ri_T;
    J.block<3, 3>(kP, 3) = skew(Ri_T * (pj - pi - vi * T + 0.5 * gravity_ * T * T));
    J.block<3, 3>(kQ, 3) = -Jr_inv * Rj.transpose() * Ri;
    J.block<3, 3>(kV, 3) = skew(Ri_T * (vj - vi + gravity_ * T));
    J = sqrt_info_ * J;
  }
  if (jacobians[1]) {
    Eigen::Map<Eigen::Matrix<double, 15, 9, Eigen::RowMajor>> J(jacobians[1]);
    J.setZero();
    J.block<3, 3>(kP, 0) = -Ri_T * T;
    J.block<3, 3>(kP, 3) = -J_p_ba;
    J.block<3, 3>(kP, 6) = -J_p_bg;
    J.block<3, 3>(kQ, 6) = -Jr_inv * E.transpose() * so3::rightJacobian(dbg_phi) * J_q_bg;
    J.block<3, 3>(kV, 0) = -Ri_T;
    J.block<3, 3>(kV, 3) = -J_v_ba;
    J.block<3, 3>(kV, 6) = -J_v_bg;
    J.block<3, 3>(kBa, 3) = -Eigen::Matrix3d::Identity();
    J.block<3, 3>(kBg, 6) = -Eigen::Matrix3d::Identity();
    J = sqrt_info_ * J;
  }
  if (jacobians[2]) {
    Eigen::Map<Eigen::Matrix<double, 15, 7, Eigen::RowMajor>> J(jacobians[2]);
    J.setZero();
    J.block<3, 3>(kP, 0) = Ri_T;
    J.block<3, 3>(kQ, 3) = Jr_inv;
    J = sqrt_info_ * J;
  }
  if (jacobians[3]) {
    Eigen::Map<Eigen::Matrix<double, 15, 9, Eigen::RowMajor>> J(jacobians[3]);
    J.setZero();
    J.block<3, 3>(kV, 0) = Ri_T;
    J.block<3, 3>(kBa, 3) = Eigen::Matrix3d::Identity();
    J.block<3, 3>(kBg, 6) = Eigen::Matrix3d::Identity();
    J = sqrt_info_ * J;
  }
  return true;
}

}  // namespace e2vins
