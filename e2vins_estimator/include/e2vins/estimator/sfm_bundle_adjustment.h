// Pieces of the window SfM shared by its source files: pose blocks and the
// Ceres bundle adjustment with reprojection-error outlier rejection.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "e2vins/estimator/sfm.h"

namespace e2vins {

// World-to-camera pose as raw Ceres parameter blocks: x_c = q_cw * x_w + t_cw.
struct SfmPose {
  double q_cw[4] = {0.0, 0.0, 0.0, 1.0};  // Eigen order x, y, z, w
  double t_cw[3] = {0.0, 0.0, 0.0};
  bool solved = false;
};

struct SfmBundleStats {
  double reprojection_rms = 0.0;  // normalized units
  int num_observations = 0;
  int num_rejected = 0;
};

// Refines every solved pose and every landmark. Gauge: the reference pose is
// held fixed and the latest frame's translation keeps its norm (scale).
// Observations beyond options.max_reprojection_error are dropped and the
// problem solved again; landmarks left with fewer than two views are erased.
bool bundleAdjustWindow(const std::vector<std::map<int64_t, Eigen::Vector2d>>& frames,
                        int reference_frame, int latest_frame, const SfmOptions& options,
                        std::vector<SfmPose>* poses, std::map<int64_t, Eigen::Vector3d>* landmarks,
                        SfmBundleStats* stats, std::string* reason);

// Reprojection error (normalized units) of a world point in a pose; +inf when
// the point is not in front of the camera.
double sfmReprojectionError(const SfmPose& pose, const Eigen::Vector3d& point,
                            const Eigen::Vector2d& observation);

}  // namespace e2vins
