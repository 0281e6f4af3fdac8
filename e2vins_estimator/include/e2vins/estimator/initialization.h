// Monocular visual-inertial initialization (DESIGN.md §3): visual SfM on the
// window (five-point on a frame pair with enough parallax, triangulation, PnP
// of the other frames, global BA), then visual-inertial alignment (gyro bias,
// velocities, gravity, metric scale by linear least squares, gravity refined
// on its tangent space).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/estimator/imu_preintegration.h"

namespace e2vins {

struct InitFrame {
  double t = 0.0;
  // feature id -> undistorted normalized coordinates (x, y) in cam0.
  std::map<int64_t, Eigen::Vector2d> features;
  // IMU preintegration from the previous InitFrame to this one (null for the
  // first). Alignment may repropagate it with the estimated gyro bias.
  std::shared_ptr<ImuPreintegration> preintegration;
};

struct InitOptions {
  double min_parallax = 30.0 / 460.0;  // normalized units (~30 px at f = 460)
  int min_correspondences = 20;
  double g_norm = 9.81;
  double max_reprojection_error = 3.0 / 460.0;  // normalized units, SfM outlier gate
  // Parallax left once the pair's rotation is removed; rejects pure rotation.
  double min_translation_parallax = 4.0 / 460.0;
  int min_pnp_points = 10;             // landmarks needed to place a window frame
  double max_gravity_norm_error = 0.5; // m/s^2, free gravity estimate vs g_norm
  double max_gyro_bias = 0.5;          // rad/s per axis; larger means a bad alignment
  double min_scale = 1e-3;             // metric per SfM unit (SfM pair baseline = 1)
  double max_scale = 1e3;
};

struct InitResult {
  // Per InitFrame, body (IMU) frame in the gravity-aligned world frame (z up,
  // origin at the first frame's body position, yaw of the first frame = 0).
  std::vector<Eigen::Quaterniond> q_wb;
  std::vector<Eigen::Vector3d> p_wb;
  std::vector<Eigen::Vector3d> v_wb;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, 9.81);  // world, as used by ImuPreintegration::residual
  double scale = 1.0;  // metric / SfM units
  // Triangulated landmarks in the world frame (metric).
  std::map<int64_t, Eigen::Vector3d> landmarks;
  double sfm_reprojection_rms = 0.0;  // normalized units, after the SfM bundle adjustment
};

// Returns false with a one-line *reason (not enough parallax, SfM failed,
// alignment ill-conditioned, scale or gravity implausible). Whatever the
// outcome, frames[1..]'s preintegrations may have been repropagated with the
// estimated gyro bias (their linearization point then equals
// result->gyro_bias on success). Features are used as given: drop dynamic
// ones before calling.
bool initializeMonocularVio(const std::vector<InitFrame>& frames, const Eigen::Matrix3d& R_bc,
                            const Eigen::Vector3d& t_bc, const InitOptions& options,
                            InitResult* result, std::string* reason);

}  // namespace e2vins
