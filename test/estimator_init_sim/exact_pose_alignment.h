// The oracle of the initialization test: the estimator's own alignment
// (gyro bias, velocities, gravity, scale) fed with the ground-truth body
// poses of a window instead of the SfM ones, and with preintegrations of the
// same IMU samples between the same frame times. What it misses of the truth
// is the IMU's share of the error; what the estimator misses beyond it is
// the share of vision.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "e2vins/common/config.h"
#include "e2vins/common/types.h"
#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace init_sim {

struct ExactPoseAlignment {
  bool ok = false;
  std::string reason;                 // why the alignment failed
  std::vector<TimedPose> window;      // metric body poses, world axes, at the frame times
  double gravity_error_deg = 0.0;     // aligned gravity vs world up
};

// frame_times: the window's frame times (camera clock; IMU time = t + config.td).
// Mirrors the initializer's gyro-bias passes and alignment call.
ExactPoseAlignment alignExactPoses(const std::vector<double>& frame_times, const std::vector<ImuSample>& imu,
                                   const sim::Trajectory& truth, const Config& config);

}  // namespace init_sim
}  // namespace e2vins
