// Monocular visual-inertial initialization: visual SfM on the
// window (five-point on a frame pair with enough parallax, triangulation, PnP
// of the other frames, global BA), then visual-inertial alignment (gyro bias,
// velocities, gravity, metric scale by linear least squares, gravity refined
// on its tangent space).
#pragma once

#include <limits>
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
  double min_parallax = 20.0 / 460.0;  // normalized units (~20 px at f = 460)
  int min_correspondences = 20;
  double g_norm = 9.81;
  double max_reprojection_error = 3.0 / 460.0;  // normalized units, SfM outlier gate
  // Parallax left once the pair's rotation is removed; rejects pure rotation.
  double min_translation_parallax = 4.0 / 460.0;
  int min_pnp_points = 10;             // landmarks needed to place a window frame
  // When the oldest frames cannot be placed (their tracks ended), initialize
  // on the newer ones if at least this many (0: all frames or nothing).
  int min_frames = 6;
  double max_gravity_norm_error = 0.5; // m/s^2, free gravity estimate vs g_norm
  double max_gyro_bias = 0.5;          // rad/s per axis; larger means a bad alignment
  double min_scale = 1e-3;             // metric per SfM unit (SfM pair baseline = 1)
  double max_scale = 1e3;
  // Refuse when the scale's relative standard deviation (alignment.h) is
  // larger: not even its factor of two is known (constant velocity, or a
  // few noisy tracks). Loose on purpose: the linear alignment's scale is a
  // starting point that the first full solve corrects, by half or more at
  // times (+-30 % windows of 2 px tracks end within 0.3 % of the path); an
  // initialization that solve would reset is refused by the estimator.
  double max_scale_rel_sigma = 0.5;
  // Refuse below this spread of the window's accelerations (m/s^2): motion
  // at constant velocity cannot tell the scale.
  double min_acc_excitation = 0.1;
};

// What an attempt saw, filled whatever its outcome (NaN where the attempt
// stopped before computing the figure).
struct InitDiagnostics {
  double span_s = 0.0;             // time from the first to the last window frame
  int frames = 0;
  int tracks = 0;                  // feature ids seen in the window
  double pair_parallax_px460 = std::numeric_limits<double>::quiet_NaN();  // the SfM pair's, px at focal 460
  double acc_excitation = std::numeric_limits<double>::quiet_NaN();       // m/s^2, std of the window's accelerations
  double free_gravity_norm = std::numeric_limits<double>::quiet_NaN();
  double scale = std::numeric_limits<double>::quiet_NaN();
  double free_scale = std::numeric_limits<double>::quiet_NaN();  // before gravity's norm was fixed
  double scale_rel_sigma = std::numeric_limits<double>::quiet_NaN();
  std::string refused_at;          // "" when accepted: input, sfm, gyro_bias, alignment, scale
};

struct InitResult {
  // The states below are of InitFrames first_frame..n-1 (the older ones could
  // not be placed, see InitOptions::min_frames), in that order.
  int first_frame = 0;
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
  InitDiagnostics diagnostics;        // also on failure
};

// One initialization attempt: what the window held, how far it got and why
// it was refused (refused_at and message empty when accepted).
struct InitAttempt {
  double t = 0.0;                  // frame time
  InitDiagnostics diagnostics;
  int tracks_left_out_dynamic = 0; // tracks the dynamicity kept out of the window
  bool accepted = false;
  std::string message;             // why refused, with its figure
};

// One line for the log: the outcome, its reason and the attempt's figures.
std::string describeInitAttempt(const InitAttempt& attempt);
// The CSV header and one row of init_attempts.csv.
std::string initAttemptCsvHeader();
std::string initAttemptCsvRow(const InitAttempt& attempt);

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
