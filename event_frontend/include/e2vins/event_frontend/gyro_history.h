// Recent gyroscope samples and their integration into body rotations
// R(t_end <- t) for the centres of small time bins (one
// rotation per bin, not per event).
#pragma once

#include <deque>
#include <vector>

#include <Eigen/Core>

#include "e2vins/common/types.h"

namespace e2vins {

class GyroHistory {
 public:
  // max_extrapolation: how far (s) past the first/last sample the angular
  // rate may be held constant before a window counts as not covered.
  explicit GyroHistory(double retention = 2.0, double max_extrapolation = 0.02);

  // Samples going back in time or non-finite are ignored (counted).
  void add(const ImuSample& sample);
  void clear() { samples_.clear(); }

  // Body rotations R(t_end <- c_i) for bin centres c_i = t_begin + (i + 0.5) dt,
  // dt = (t_end - t_begin) / bins, from the gyroscope minus bias (rate linearly
  // interpolated between samples). Returns false when the samples do not cover
  // [t_begin, t_end] within max_extrapolation.
  bool rotationsToEnd(double t_begin, double t_end, int bins, const Eigen::Vector3d& gyro_bias,
                      std::vector<Eigen::Matrix3d>* rotations) const;

  // Body rotation R(t_end <- t_begin) (maps body vectors at t_begin into the
  // body frame at t_end); false when the samples do not cover the interval.
  bool rotationBetween(double t_begin, double t_end, const Eigen::Vector3d& gyro_bias,
                       Eigen::Matrix3d* rotation) const;

  // Bias-corrected angular rate at t (held constant outside the samples).
  Eigen::Vector3d rateAt(double t, const Eigen::Vector3d& gyro_bias) const;

  bool empty() const { return samples_.empty(); }
  double newestTime() const { return samples_.empty() ? -1e300 : samples_.back().t; }
  size_t rejected() const { return rejected_; }

 private:
  double retention_, max_extrapolation_;
  std::deque<ImuSample> samples_;
  size_t rejected_ = 0;
};

}  // namespace e2vins
