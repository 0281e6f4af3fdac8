// Initialization from rest: a camera that stands still (the start of a
// handheld recording, a car waiting at a junction) cannot give the monocular
// structure-from-motion its parallax, but the IMU alone gives what the
// estimator needs there: gravity's direction from the mean specific force,
// the gyroscope bias from the mean rate, and zero velocity. The metric scale
// then comes from the IMU as soon as the camera moves, the way it does after
// any initialization.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/common/types.h"

namespace e2vins {

struct RestInitOptions {
  double min_rest_s = 1.0;              // the frames at rest must span this long
  double max_gravity_norm_error = 0.5;  // m/s^2: |mean specific force| against g_norm
  // m/s^2: the mean specific force of the first and second half of the rest
  // must agree within this plus four standard deviations of their difference
  // (from the samples' own scatter, whatever noise the config states).
  double max_half_difference = 0.1;
  double max_gyro_rate = 0.1;           // rad/s: |mean rate| (a bias larger than this is a fault)
  double g_norm = 9.81;
  // The image: a track stands still when it stays within this many pixels
  // (at a virtual focal of 460) of where it was at the start of the rest; a
  // hand's tremor moves the view fast but not far. Traffic crossing the view
  // may take the other tracks.
  double max_track_excursion_px460 = 3.0;
  double min_still_share = 0.5;
  int min_tracks = 10;
};

struct RestInitResult {
  Eigen::Quaterniond q_wb = Eigen::Quaterniond::Identity();  // body in the gravity-aligned world, yaw 0
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_specific_force = Eigen::Vector3d::Zero();  // body frame
  double span_s = 0.0;
  double half_difference = 0.0;        // m/s^2
  double half_difference_limit = 0.0;  // m/s^2, what the samples' scatter allows
};

// tracks: per track seen over the whole interval, its normalized positions
// in time order. True when enough of them stood still (see RestInitOptions).
bool tracksStoodStill(const std::vector<std::vector<Eigen::Vector2d>>& tracks, const RestInitOptions& options);

// samples: the IMU over the rest, in time order. False with a one-line
// reason when the samples do not describe a camera at rest.
bool initializeFromRest(const std::vector<ImuSample>& samples, const RestInitOptions& options,
                        RestInitResult* result, std::string* reason);

}  // namespace e2vins
