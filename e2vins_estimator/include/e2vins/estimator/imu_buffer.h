// The IMU samples the window has not integrated yet: kept in time order, cut
// at each frame time into the preintegration of the interval ending there,
// and replayed by the latest-state propagation.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>

#include <Eigen/Core>

#include "e2vins/common/types.h"
#include "e2vins/estimator/imu_preintegration.h"

namespace e2vins {

class ImuBuffer {
 public:
  // Keeps a finite sample newer than the last one; drops (and counts) any other.
  bool add(const ImuSample& sample);
  // The first frame of a window, at time t: the next interval starts there.
  void startAt(double t);
  // The preintegration at biases ba, bg from the last cut to t; the next
  // interval starts at t. False when no IMU lies in the interval.
  bool cutAt(double t, const Eigen::Vector3d& ba, const Eigen::Vector3d& bg, const ImuNoise& noise,
             std::shared_ptr<ImuPreintegration>* interval);
  // The sample interpolated at the last cut.
  const ImuSample& lastCut() const { return cut_; }
  // The samples after the last cut.
  const std::deque<ImuSample>& pending() const { return samples_; }
  // The window starts over; the samples stay for its next first frame.
  void forgetCut() { have_cut_ = false; }
  // Forgets the samples, the last cut and the last sample time (the count of
  // dropped samples stays).
  void clear();
  uint64_t dropped() const { return dropped_; }

 private:
  ImuSample interpolate(double t) const;

  std::deque<ImuSample> samples_;
  ImuSample cut_;
  bool have_cut_ = false;
  uint64_t dropped_ = 0;
  double last_t_ = -1e300;
};

}  // namespace e2vins
