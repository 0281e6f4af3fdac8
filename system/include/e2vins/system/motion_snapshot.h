// What the event front end needs of the estimator for translation
// compensation, copied right after a frame's solve. The front end of a later
// frame reads the copy, so it can run while the estimator solves the next
// frame, and the copy it reads is fixed by frame order (runs stay identical).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/common/camera_model.h"
#include "e2vins/common/types.h"
#include "e2vins/event_frontend/event_frontend.h"

namespace e2vins {

class Estimator;

struct MotionSnapshot {
  bool initialized = false;
  TimedPose pose;  // latest IMU-propagated body pose
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // world frame
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Matrix4d body_T_cam = Eigen::Matrix4d::Identity();
  std::vector<Eigen::Vector3d> landmarks;  // world frame
  // Per landmark: its weight says static (>= 0.5). Dynamic ones would lend
  // their (wrong) depth to the static world around them.
  std::vector<bool> static_landmark;
};

MotionSnapshot takeMotionSnapshot(const Estimator& estimator);

struct MotionHint {
  Eigen::Vector3d body_velocity = Eigen::Vector3d::Zero();
  double median_depth = 0.0;
  std::vector<FeatureDepth> feature_depths;  // static landmarks' pixels in `camera`
};

// The hint for a frame at time t: the snapshot's pose moved on at its
// velocity to t (the snapshot is up to a frame old). False when the
// snapshot is uninitialized or has fewer than 5 landmarks in front.
bool motionHintAt(const MotionSnapshot& snapshot, const CameraModel* camera, double t, MotionHint* hint);

}  // namespace e2vins
