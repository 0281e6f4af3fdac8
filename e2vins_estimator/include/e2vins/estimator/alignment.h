// Visual-inertial alignment: ties the up-to-scale SfM window
// to the preintegrated IMU: gyroscope bias, per-frame velocities, gravity and
// metric scale by linear least squares, gravity refined on its tangent space.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/estimator/imu_preintegration.h"

namespace e2vins {

// Gyro bias correction from the rotation mismatch between consecutive visual
// body rotations R_sb (R_sb[k] = R_s,ck * R_bc^T) and preintegrated rotations
// preintegrations[k] (frame k-1 -> k; index 0 unused). Linearized at each
// preintegration's own gyro bias; returns the absolute new bias, or false
// when the system is degenerate.
bool solveGyroBias(const std::vector<Eigen::Quaterniond>& q_sb,
                   const std::vector<std::shared_ptr<ImuPreintegration>>& preintegrations,
                   Eigen::Vector3d* gyro_bias, std::string* reason);

struct LinearAlignment {
  std::vector<Eigen::Vector3d> v_s;  // velocity of each body frame, SfM frame axes, m/s
  Eigen::Vector3d gravity_s = Eigen::Vector3d::Zero();  // in SfM frame axes, "up" (a = R f - g)
  double scale = 0.0;                // metric per SfM unit
  // Standard deviation of the scale over the scale, from the refined least
  // squares and its own residuals (the stated IMU noise is not trusted):
  // how well the window's motion makes the scale observable.
  double scale_rel_sigma = 0.0;
  double free_gravity_norm = 0.0;    // |g| and scale of the first, free-gravity solve
  double free_scale = 0.0;
};

// Body rotations q_sb, camera positions p_sc (SfM units), camera position in
// the body t_bc (metric). Solves velocities, gravity and scale, then refines
// gravity with its norm fixed to g_norm. Fails (with *reason) for a non-positive scale, a free
// gravity norm off by more than max_gravity_norm_error, or a degenerate system.
bool alignVisualInertial(const std::vector<Eigen::Quaterniond>& q_sb,
                         const std::vector<Eigen::Vector3d>& p_sc,
                         const std::vector<std::shared_ptr<ImuPreintegration>>& preintegrations,
                         const Eigen::Vector3d& t_bc, double g_norm,
                         double max_gravity_norm_error, LinearAlignment* result,
                         std::string* reason);

// Rotation R_ws that maps the gravity direction (SfM frame) to +z and zeroes
// the yaw of the body rotation R_sb0.
Eigen::Matrix3d gravityAlignedRotation(const Eigen::Vector3d& gravity_s,
                                       const Eigen::Matrix3d& R_sb0);

}  // namespace e2vins
