// Standstill: the camera did not move between two window frames. Seen by
// both sensors at once, so that neither a smooth drive (small gyro rates) nor
// a view filled by movers (small flow on the mover) is taken for one: the
// gyroscope turns slowly, and a good share of the tracks did not move.
#pragma once

#include <vector>

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

#include "e2vins/estimator/imu_preintegration.h"

namespace e2vins {

struct StandstillOptions {
  double max_gyro_rate = 0.1;     // rad/s: |mean bias-corrected rate| over the interval
  double still_px_per_s = 4.0;    // a track moving slower than this (image speed) stands still
  double min_still_share = 0.3;   // of the tracks that were tracked into the frame
  int min_tracks = 10;
};

// track_speed_px_per_s: the image speed of each track that was tracked into
// the newest frame (new tracks have none), from the tracker's last step.
bool isStandstill(const ImuPreintegration& interval, const Eigen::Vector3d& gyro_bias,
                  const std::vector<double>& track_speed_px_per_s, const StandstillOptions& options = {});

// Zero-velocity update: the velocity block of a speed-bias parameter
// [v, b_a, b_g] is zero within sigma (m/s).
class ZeroVelocityFactor : public ceres::SizedCostFunction<3, 9> {
 public:
  explicit ZeroVelocityFactor(double sigma) : inv_sigma_(1.0 / sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double inv_sigma_;
};

}  // namespace e2vins
