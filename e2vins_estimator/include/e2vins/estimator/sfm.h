// Visual structure from motion on the initialization window (cam0 normalized
// coordinates, monocular): the up-to-scale geometry that visual-inertial
// alignment later makes metric.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace e2vins {

struct SfmOptions {
  double min_parallax = 30.0 / 460.0;        // mean raw displacement for the pair, normalized
  // Mean displacement left after removing the pair's relative rotation: what
  // only translation produces. Rejects pure rotation.
  double min_translation_parallax = 4.0 / 460.0;
  int min_correspondences = 20;              // features shared by the pair
  int min_pnp_points = 10;                   // landmarks needed to place another frame
  double max_reprojection_error = 3.0 / 460.0;  // outlier gate, normalized units
  double min_triangulation_angle_deg = 0.5;  // ray angle below which a landmark is not made
  int ba_max_iterations = 100;
  // > 0: when an older frame cannot be placed (its tracks ended before the
  // pair), solve the newest frames from the one after it on, if at least
  // this many; 0: every frame must be placed.
  int min_frames = 0;
  // No frame qualifies with the latest: look for the pair among the other
  // frames of the window (false: the latest must be in the pair).
  bool pair_inside_window = true;
  // Pairs that get as far as the five-point method, at most (each costs a
  // relative pose and, if that succeeds, the chain through the window).
  int max_pairs_tried = 4;
};

struct SfmResult {
  // Camera (cam0) pose per window frame in the SfM frame (= camera frame of
  // the pair's older frame), up to one common scale: x_sfm = R_wc * x_c + p_wc.
  std::vector<Eigen::Quaterniond> q_wc;
  std::vector<Eigen::Vector3d> p_wc;
  std::map<int64_t, Eigen::Vector3d> landmarks;  // in the SfM frame
  // Frames before first_frame could not be placed (SfmOptions::min_frames):
  // the vectors below hold frames first_frame..n-1 only, and the frame
  // indices count from first_frame.
  int first_frame = 0;
  int reference_frame = -1;  // older frame of the pair (identity pose)
  int partner_frame = -1;    // newer frame of the pair (|p_wc| = 1), the latest where it qualifies
  double reprojection_rms = 0.0;  // normalized units, after BA, inliers only
  int num_observations = 0;       // inlier observations used by the final BA
  double pair_parallax = 0.0;              // mean raw displacement of the pair, normalized
  double pair_translation_parallax = 0.0;  // median after the best rotation-only fit
};

// Per frame: feature id -> normalized (x, y). Returns false with a one-line
// *reason when no pair qualifies or a frame cannot be placed.
bool solveWindowSfm(const std::vector<std::map<int64_t, Eigen::Vector2d>>& frames,
                    const SfmOptions& options, SfmResult* result, std::string* reason);

// Linear multi-view triangulation (DLT) of one point from camera poses
// (R_cw, t_cw: x_c = R_cw x_w + t_cw) and normalized observations.
Eigen::Vector3d triangulateDlt(const std::vector<Eigen::Matrix3d>& R_cw,
                               const std::vector<Eigen::Vector3d>& t_cw,
                               const std::vector<Eigen::Vector2d>& observations);

}  // namespace e2vins
