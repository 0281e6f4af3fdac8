// Plain data types shared by every E2-VINS library. No ROS headers here:
// nodes convert messages into these.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace e2vins {

struct ImuSample {
  double t = 0.0;                                  // s
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();   // m/s^2, specific force
  Eigen::Vector3d gyr = Eigen::Vector3d::Zero();   // rad/s
};

struct Event {
  double t = 0.0;      // s
  uint16_t x = 0;      // pixel column
  uint16_t y = 0;      // pixel row
  bool polarity = false;
};

// One tracked feature seen in one camera at one frame.
struct FeatureObservation {
  int64_t id = 0;          // track id, unique over the run
  int camera = 0;          // 0 = cam0, 1 = cam1
  double u = 0.0, v = 0.0; // distorted pixel
  double x = 0.0, y = 0.0; // undistorted normalized plane (z = 1)
  double vx = 0.0, vy = 0.0; // velocity on the normalized plane, 1/s
  double dynamicity = 0.0;   // event evidence in [0, 1], 0 when unknown
};

struct FeatureFrame {
  double t = 0.0;
  std::vector<FeatureObservation> features;
  // False when the dynamicity came from maps made without the full motion
  // compensation (before the estimator has a velocity, the near static
  // field of a forward-moving camera smears like a mover): the estimator
  // then does not let it veto features at initialization.
  bool dynamicity_may_veto = true;
};

// A pose of the body (IMU) frame in the world frame.
struct TimedPose {
  double t = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

}  // namespace e2vins
