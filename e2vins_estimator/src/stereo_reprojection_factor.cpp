#include "e2vins/estimator/stereo_reprojection_factor.h"

#include <cmath>

#include "e2vins/estimator/pose_manifold.h"
#include "e2vins/estimator/so3.h"

namespace e2vins {
namespace {

using so3::skew;
using RowJ7 = Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>>;

// Residual of a cam1 point and the scaled Jacobian of the projection; false
// at (numerically) zero depth so that Ceres rejects the step.
bool project(const Eigen::Vector3d& P_c1, const Eigen::Vector3d& observed, double scale, double* residuals,
             Eigen::Matrix<double, 2, 3>* Jproj) {
  const double z = P_c1.z();
  if (std::abs(z) < 1e-12) return false;
  Eigen::Map<Eigen::Vector2d> r(residuals);
  r = scale * (P_c1.head<2>() / z - observed.head<2>());
  *Jproj << 1.0 / z, 0, -P_c1.x() / (z * z), 0, 1.0 / z, -P_c1.y() / (z * z);
  *Jproj *= scale;
  return true;
}

// d P_c1 / d(extrinsic of cam1) for P_c1 = R1^T (P_b - t1).
void cam1ExtrinsicJacobian(const Eigen::Matrix<double, 2, 3>& Jproj, const Eigen::Matrix3d& R1,
                           const Eigen::Vector3d& P_c1, double* jacobian) {
  RowJ7 J(jacobian);
  J.setZero();
  J.leftCols<3>() = Jproj * (-R1.transpose());
  J.middleCols<3>(3) = Jproj * skew(P_c1);
}

}  // namespace

StereoReprojectionFactor::StereoReprojectionFactor(const Eigen::Vector3d& pt_i, const Eigen::Vector3d& pt_right_j,
                                                   double sqrt_info)
    : pt_i_(pt_i), pt_right_j_(pt_right_j), sqrt_info_(sqrt_info) {}

bool StereoReprojectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                        double** jacobians) const {
  const Eigen::Vector3d pi = posePosition(parameters[0]);
  const Eigen::Matrix3d Ri = poseRotation(parameters[0]).toRotationMatrix();
  const Eigen::Vector3d pj = posePosition(parameters[1]);
  const Eigen::Matrix3d Rj = poseRotation(parameters[1]).toRotationMatrix();
  const Eigen::Vector3d t0 = posePosition(parameters[2]);
  const Eigen::Matrix3d R0 = poseRotation(parameters[2]).toRotationMatrix();
  const Eigen::Vector3d t1 = posePosition(parameters[3]);
  const Eigen::Matrix3d R1 = poseRotation(parameters[3]).toRotationMatrix();
  const double lambda = parameters[4][0];
  if (!std::isfinite(lambda) || lambda == 0.0) return false;

  const Eigen::Vector3d P_ci = pt_i_ / lambda;
  const Eigen::Vector3d P_bi = R0 * P_ci + t0;
  const Eigen::Vector3d P_w = Ri * P_bi + pi;
  const Eigen::Vector3d P_bj = Rj.transpose() * (P_w - pj);
  const Eigen::Vector3d P_c1 = R1.transpose() * (P_bj - t1);
  Eigen::Matrix<double, 2, 3> Jproj;
  if (!project(P_c1, pt_right_j_, sqrt_info_, residuals, &Jproj)) return false;
  if (!jacobians) return true;

  const Eigen::Matrix3d R1t_Rjt = R1.transpose() * Rj.transpose();
  if (jacobians[0]) {
    RowJ7 J(jacobians[0]);
    J.setZero();
    J.leftCols<3>() = Jproj * R1t_Rjt;
    J.middleCols<3>(3) = Jproj * (-R1t_Rjt * Ri * skew(P_bi));
  }
  if (jacobians[1]) {
    RowJ7 J(jacobians[1]);
    J.setZero();
    J.leftCols<3>() = Jproj * (-R1t_Rjt);
    J.middleCols<3>(3) = Jproj * R1.transpose() * skew(P_bj);
  }
  if (jacobians[2]) {
    RowJ7 J(jacobians[2]);
    J.setZero();
    J.leftCols<3>() = Jproj * R1t_Rjt * Ri;
    J.middleCols<3>(3) = Jproj * (-R1t_Rjt * Ri * R0 * skew(P_ci));
  }
  if (jacobians[3]) cam1ExtrinsicJacobian(Jproj, R1, P_c1, jacobians[3]);
  if (jacobians[4]) {
    Eigen::Map<Eigen::Vector2d> J(jacobians[4]);
    J = Jproj * R1t_Rjt * Ri * R0 * (-pt_i_ / (lambda * lambda));
  }
  return true;
}

StereoSameFrameFactor::StereoSameFrameFactor(const Eigen::Vector3d& pt_i, const Eigen::Vector3d& pt_right_i,
                                             double sqrt_info)
    : pt_i_(pt_i), pt_right_i_(pt_right_i), sqrt_info_(sqrt_info) {}

bool StereoSameFrameFactor::Evaluate(double const* const* parameters, double* residuals,
                                     double** jacobians) const {
  const Eigen::Vector3d t0 = posePosition(parameters[0]);
  const Eigen::Matrix3d R0 = poseRotation(parameters[0]).toRotationMatrix();
  const Eigen::Vector3d t1 = posePosition(parameters[1]);
  const Eigen::Matrix3d R1 = poseRotation(parameters[1]).toRotationMatrix();
  const double lambda = parameters[2][0];
  if (!std::isfinite(lambda) || lambda == 0.0) return false;

  const Eigen::Vector3d P_ci = pt_i_ / lambda;
  const Eigen::Vector3d P_b = R0 * P_ci + t0;
  const Eigen::Vector3d P_c1 = R1.transpose() * (P_b - t1);
  Eigen::Matrix<double, 2, 3> Jproj;
  if (!project(P_c1, pt_right_i_, sqrt_info_, residuals, &Jproj)) return false;
  if (!jacobians) return true;

  if (jacobians[0]) {
    RowJ7 J(jacobians[0]);
    J.setZero();
    J.leftCols<3>() = Jproj * R1.transpose();
    J.middleCols<3>(3) = Jproj * (-R1.transpose() * R0 * skew(P_ci));
  }
  if (jacobians[1]) cam1ExtrinsicJacobian(Jproj, R1, P_c1, jacobians[1]);
  if (jacobians[2]) {
    Eigen::Map<Eigen::Vector2d> J(jacobians[2]);
    J = Jproj * R1.transpose() * R0 * (-pt_i_ / (lambda * lambda));
  }
  return true;
}

}  // namespace e2vins
