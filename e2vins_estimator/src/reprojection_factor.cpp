#include "e2vins/estimator/reprojection_factor.h"

#include <cmath>

#include "e2vins/estimator/pose_manifold.h"
#include "e2vins/estimator/so3.h"

namespace e2vins {

namespace {

// Shared evaluation. td_jacobian (may be null) receives d r / d td when
// use_td; the observation points are already shifted by the caller.
bool evaluateReprojection(double const* const* parameters, const Eigen::Vector3d& pt_i,
                          const Eigen::Vector3d& pt_j, const Eigen::Vector3d& dpti_dtd,
                          const Eigen::Vector2d& dptj_dtd, double scale, bool use_td,
                          double* residuals, double** jacobians) {
  using so3::skew;
  const Eigen::Vector3d pi = posePosition(parameters[0]);
  const Eigen::Matrix3d Ri = poseRotation(parameters[0]).toRotationMatrix();
  const Eigen::Vector3d pj = posePosition(parameters[1]);
  const Eigen::Matrix3d Rj = poseRotation(parameters[1]).toRotationMatrix();
  const Eigen::Vector3d tbc = posePosition(parameters[2]);
  const Eigen::Matrix3d Rbc = poseRotation(parameters[2]).toRotationMatrix();
  const double lambda = parameters[3][0];
  if (!std::isfinite(lambda) || lambda == 0.0) return false;

  const Eigen::Vector3d P_ci = pt_i / lambda;
  const Eigen::Vector3d P_bi = Rbc * P_ci + tbc;
  const Eigen::Vector3d P_w = Ri * P_bi + pi;
  const Eigen::Vector3d P_bj = Rj.transpose() * (P_w - pj);
  const Eigen::Vector3d P_cj = Rbc.transpose() * (P_bj - tbc);
  const double z = P_cj.z();
  // A point at (numerically) zero depth cannot be projected; let Ceres reject
  // the step instead of producing inf.
  if (std::abs(z) < 1e-12) return false;

  Eigen::Map<Eigen::Vector2d> r(residuals);
  r = scale * (P_cj.head<2>() / z - pt_j.head<2>());
  if (!jacobians) return true;

  Eigen::Matrix<double, 2, 3> Jproj;
  Jproj << 1.0 / z, 0, -P_cj.x() / (z * z), 0, 1.0 / z, -P_cj.y() / (z * z);
  Jproj *= scale;
  const Eigen::Matrix3d Rcb_Rjt = Rbc.transpose() * Rj.transpose();
  const Eigen::Matrix3d R_ci_to_cj = Rcb_Rjt * Ri * Rbc;

  if (jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[0]);
    J.setZero();
    J.leftCols<3>() = Jproj * Rcb_Rjt;
    J.middleCols<3>(3) = Jproj * (-Rcb_Rjt * Ri * skew(P_bi));
  }
  if (jacobians[1]) {
    Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[1]);
    J.setZero();
    J.leftCols<3>() = Jproj * (-Rcb_Rjt);
    J.middleCols<3>(3) = Jproj * Rbc.transpose() * skew(P_bj);
  }
  if (jacobians[2]) {
    Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[2]);
    J.setZero();
    const Eigen::Matrix3d R_ji = Rj.transpose() * Ri;
    J.leftCols<3>() = Jproj * Rbc.transpose() * (R_ji - Eigen::Matrix3d::Identity());
    J.middleCols<3>(3) = Jproj * (skew(P_cj) - R_ci_to_cj * skew(P_ci));
  }
  if (jacobians[3]) {
    Eigen::Map<Eigen::Vector2d> J(jacobians[3]);
    J = Jproj * R_ci_to_cj * (-pt_i / (lambda * lambda));
  }
  if (use_td && jacobians[4]) {
    Eigen::Map<Eigen::Vector2d> J(jacobians[4]);
    J = Jproj * R_ci_to_cj * (dpti_dtd / lambda) - scale * dptj_dtd;
  }
  return true;
}

double weightOf(const double* weight) { return weight ? *weight : 1.0; }

}  // namespace

ReprojectionFactor::ReprojectionFactor(const Eigen::Vector3d& pt_i, const Eigen::Vector3d& pt_j,
                                       double sqrt_info, const double* weight)
    : sqrt_info_(sqrt_info), weight_(weight) {
  obs_.pt_i = pt_i;
  obs_.pt_j = pt_j;
}

bool ReprojectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  return evaluateReprojection(parameters, obs_.pt_i, obs_.pt_j, Eigen::Vector3d::Zero(),
                              Eigen::Vector2d::Zero(), sqrt_info_ * weightOf(weight_), false,
                              residuals, jacobians);
}

ReprojectionTdFactor::ReprojectionTdFactor(const ReprojectionObservation& obs, double sqrt_info,
                                           const double* weight)
    : obs_(obs), sqrt_info_(sqrt_info), weight_(weight) {}

bool ReprojectionTdFactor::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const double td = parameters[4][0];
  const Eigen::Vector3d vel_i(obs_.vel_i.x(), obs_.vel_i.y(), 0.0);
  const Eigen::Vector3d vel_j(obs_.vel_j.x(), obs_.vel_j.y(), 0.0);
  const Eigen::Vector3d pt_i = obs_.pt_i - (td - obs_.td_i) * vel_i;
  const Eigen::Vector3d pt_j = obs_.pt_j - (td - obs_.td_j) * vel_j;
  return evaluateReprojection(parameters, pt_i, pt_j, -vel_i, -obs_.vel_j,
                              sqrt_info_ * weightOf(weight_), true, residuals, jacobians);
}

}  // namespace e2vins
