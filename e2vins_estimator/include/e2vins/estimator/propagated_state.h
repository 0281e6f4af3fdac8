// The newest state carried forward at IMU rate between frames, so that
// poses can be output faster than the camera: midpoint steps in the world
// frame from the last solved frame at that frame's biases.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/common/types.h"

namespace e2vins {

class PropagatedState {
 public:
  // Zero state at time 0, not valid.
  void clear();
  // Stops propagating until the next restartFrom().
  void invalidate() { valid_ = false; }
  bool valid() const { return valid_; }
  // Starts over from a solved frame state; imu is the sample at that time.
  void restartFrom(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Eigen::Vector3d& v,
                   const Eigen::Vector3d& ba, const Eigen::Vector3d& bg, const ImuSample& imu);
  // One step to a newer sample (ignored while not valid).
  void propagate(const ImuSample& sample, const Eigen::Vector3d& gravity);

  double time() const { return t_; }
  const Eigen::Vector3d& position() const { return p_; }
  const Eigen::Quaterniond& rotation() const { return q_; }
  const Eigen::Vector3d& velocity() const { return v_; }
  const Eigen::Vector3d& accBias() const { return ba_; }
  const Eigen::Vector3d& gyroBias() const { return bg_; }

 private:
  double t_ = 0.0;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba_ = Eigen::Vector3d::Zero(), bg_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  ImuSample imu_;  // the sample the state is at
  bool valid_ = false;
};

}  // namespace e2vins
