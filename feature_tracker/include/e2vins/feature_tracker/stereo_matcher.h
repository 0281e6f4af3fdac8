// Finds the cam0 features of a frame in the cam1 image of the same instant.
// ROS-free: two grayscale cv::Mats and the cam0 FeatureFrame in, cam1 observations out.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "e2vins/common/camera_model.h"
#include "e2vins/common/config.h"
#include "e2vins/common/types.h"
#include "e2vins/feature_tracker/tracker_input_error.h"

namespace e2vins {

// Why candidates were not matched, for logs and tests.
struct StereoMatchStats {
  size_t candidates = 0;        // cam0 observations offered
  size_t lost = 0;              // KLT found nothing
  size_t outside = 0;           // landed at the image border, or not liftable
  size_t not_round_trip = 0;    // right -> left did not come back (flow_back)
  size_t dissimilar = 0;        // the two windows do not correlate
  size_t off_epipolar = 0;      // too far from the epipolar line
  size_t behind_camera = 0;     // triangulates behind cam0 or cam1
  size_t matched = 0;
};

class StereoMatcher {
 public:
  // Reads the image size, flow_back and, for cameras 0 and 1, the model and
  // body_T_cam. Throws std::invalid_argument when the config is not stereo
  // or a camera model is missing.
  explicit StereoMatcher(const Config& config);

  // For each cam0 observation of `left` (camera 0) found in `right_gray`: a
  // camera 1 observation with the same id, the distorted cam1 pixel, its
  // undistorted normalized point through the cam1 model, zero velocity and
  // the cam0 dynamicity. Found = pyramidal KLT from the left pixel, clear
  // of the border, back within 1 px of it (when flow_back), windows that
  // correlate, within 2 px of the epipolar line and in front of both
  // cameras (the last two only with a baseline). Both images CV_8UC1 of the
  // configured size, else TrackerInputError (one line); the caller then
  // keeps the frame mono.
  std::vector<FeatureObservation> match(const cv::Mat& left_gray, const cv::Mat& right_gray,
                                        const FeatureFrame& left, StereoMatchStats* stats = nullptr) const;

  // cam1 <- cam0: X_cam1 = R X_cam0 + t.
  const Eigen::Matrix3d& rotationCam1FromCam0() const { return r_10_; }
  const Eigen::Vector3d& translationCam1FromCam0() const { return t_10_; }
  // Whether the extrinsics hold a baseline to check geometry against (a zero
  // baseline, e.g. extrinsics still to be calibrated, skips those checks).
  bool hasBaseline() const { return has_baseline_; }

 private:
  void validateInput(const cv::Mat& left_gray, const cv::Mat& right_gray) const;
  // The checks that use the relative pose; false (and counted) on failure.
  bool geometryIsConsistent(const Eigen::Vector3d& left_ray, const Eigen::Vector3d& right_ray,
                            StereoMatchStats* stats) const;

  int width_, height_;
  bool flow_back_;
  std::shared_ptr<const CameraModel> left_model_, right_model_;
  Eigen::Matrix3d r_10_;
  Eigen::Vector3d t_10_;
  Eigen::Matrix3d essential_;      // x1^T E x0 = 0 on the normalized planes
  bool has_baseline_;
  double epipolar_tolerance_;      // on cam1's normalized plane
};

}  // namespace e2vins
