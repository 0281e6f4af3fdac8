// The frame states of the estimator's window: per slot the
// frame time, the pose and speed/bias blocks the solver estimates, the
// standstill flag and the IMU preintegration from the previous slot.
// Slots 0..newest() are filled; the capacity is window_size + 1.
//
// The block addresses belong to the slot index, not to the frame: removing a
// slot moves the later frames' data one slot down, so whoever holds block
// addresses (the marginalization prior) remaps them.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/estimator/imu_preintegration.h"
#include "e2vins/estimator/pose_manifold.h"

namespace e2vins {

class SlidingWindow {
 public:
  explicit SlidingWindow(int capacity) : slots_(capacity) {}

  int capacity() const { return static_cast<int>(slots_.size()); }
  int newest() const { return newest_; }  // -1: empty
  // Empties every slot.
  void clear();
  // Fills the slot after the newest with a frame at time t (identity pose,
  // zero speed and biases, no preintegration) and returns its index.
  int append(double t);
  // Removes slot k; the later slots move one down.
  void remove(int k);
  // Removes slot k < newest() and extends its preintegration by the next
  // slot's, so that the frame moving into slot k keeps an unbroken interval.
  void removeJoiningImu(int k);

  double time(int k) const { return slots_[k].t; }
  bool atRest(int k) const { return slots_[k].at_rest; }
  Eigen::Map<const Eigen::Vector3d> position(int k) const { return posePosition(slots_[k].pose); }
  Eigen::Quaterniond rotation(int k) const { return poseRotation(slots_[k].pose); }
  Eigen::Map<const Eigen::Vector3d> velocity(int k) const {
    return Eigen::Map<const Eigen::Vector3d>(slots_[k].speedbias);
  }
  Eigen::Map<const Eigen::Vector3d> accBias(int k) const {
    return Eigen::Map<const Eigen::Vector3d>(slots_[k].speedbias + 3);
  }
  Eigen::Map<const Eigen::Vector3d> gyroBias(int k) const {
    return Eigen::Map<const Eigen::Vector3d>(slots_[k].speedbias + 6);
  }
  // Null for slot 0 and before the IMU reached the frame.
  const std::shared_ptr<ImuPreintegration>& preintegration(int k) const { return slots_[k].pre; }

  void setPose(int k, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) { writePose(p, q, slots_[k].pose); }
  void setVelocity(int k, const Eigen::Vector3d& v);
  void setBiases(int k, const Eigen::Vector3d& ba, const Eigen::Vector3d& bg);
  void setAtRest(int k, bool at_rest) { slots_[k].at_rest = at_rest; }
  void setPreintegration(int k, std::shared_ptr<ImuPreintegration> pre) { slots_[k].pre = std::move(pre); }
  // Moves every filled slot rigidly: position x -> R (x - from) + to, and
  // rotation and velocity by R (undoing the drift of the gauge freedoms).
  void transform(const Eigen::Matrix3d& R, const Eigen::Vector3d& from, const Eigen::Vector3d& to);

  // Parameter blocks of slot k, [p q] (pose_manifold.h) and [v ba bg], for
  // the solver to estimate and the prior to refer to.
  double* poseBlock(int k) { return slots_[k].pose; }
  double* speedBiasBlock(int k) { return slots_[k].speedbias; }
  const double* poseBlock(int k) const { return slots_[k].pose; }

 private:
  struct Slot {
    double t = 0.0;
    bool at_rest = false;  // the camera stood still at this frame (standstill.h)
    double pose[7] = {0, 0, 0, 0, 0, 0, 1};
    double speedbias[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    std::shared_ptr<ImuPreintegration> pre;  // from the previous slot to this one
  };
  std::vector<Slot> slots_;
  int newest_ = -1;
};

}  // namespace e2vins
