// One run of the estimator on a simulated sequence fed by the tracker's
// KLT tracks or by OracleTracks (see oracle_tracks.h), IMU from the
// simulator, no bag in between. Mode off (no events are simulated).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "e2vins/sim/options.h"

namespace e2vins {
namespace sim {

struct TrackOracleOptions {
  bool truth_tracks = true;
  double pixel_noise = 0.0;  // px, truth tracks only
  uint64_t noise_seed = 1;
  // s into the sequence where the run starts (earlier IMU and frames are
  // not given): a start one frame later finds other corners, a run is one
  // sample (README, Status).
  double start_s = 0.0;
};

struct TrackOracleResult {
  bool initialized = false;
  uint64_t resets = 0;
  size_t frames = 0;                 // given to the estimator
  size_t observations_dropped = 0;   // truth tracks: observations without a true point
  std::vector<Eigen::Vector3d> estimated, truth;  // body positions at the estimated poses
};

// sim.out_dir gets groundtruth.txt, imu_biases.txt, config/ and the run's
// trajectory_tum.txt, timing.csv, weights.csv (ready for tools/evaluate).
// Throws std::runtime_error naming the path when it cannot write there.
// progress(t) is called about once per simulated second.
TrackOracleResult runTrackOracle(SimOptions sim, const TrackOracleOptions& options,
                                 const std::function<void(double)>& progress = {});

}  // namespace sim
}  // namespace e2vins
