// Ground-truth feature tracks on the simulator: the tracker decides which
// features exist and for how long, and each observation is replaced by the
// exact projection of the static world point seen at the feature's
// detection (rendered depth, true pose), optionally plus independent pixel
// noise. Feeding these to the estimator separates what the tracker's error
// costs from what the IMU and the estimator do on their own.
#pragma once

#include <cstdint>
#include <map>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "e2vins/common/camera_model.h"
#include "e2vins/common/types.h"
#include "e2vins/sim/renderer.h"
#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace sim {

class OracleTracks {
 public:
  // pixel_noise: sigma (px) of independent Gaussian noise per observation.
  OracleTracks(const CameraModel& camera, const Eigen::Isometry3d& body_T_cam, double pixel_noise,
               uint64_t noise_seed);

  // Replaces the tracked positions of `frame` (taken at body pose `body`,
  // with `rendered` its render) by the true ones. Features first seen on a
  // moving object, on the sky, or whose point is no longer in front of the
  // camera are dropped.
  void apply(const BodyState& body, const RenderOutput& rendered, FeatureFrame* frame);

  size_t featuresDropped() const { return dropped_; }

 private:
  struct Truth {
    bool usable = false;
    Eigen::Vector3d world = Eigen::Vector3d::Zero();
    double prev_t = 0.0;
    Eigen::Vector2d prev_xy = Eigen::Vector2d::Zero();
    bool has_prev = false;
  };

  const CameraModel& camera_;
  Eigen::Isometry3d body_T_cam_;
  double pixel_noise_;
  cv::RNG rng_;
  std::map<int64_t, Truth> truth_;
  size_t dropped_ = 0;
};

}  // namespace sim
}  // namespace e2vins
