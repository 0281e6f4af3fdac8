// Preintegrations of a window from raw IMU samples, built as the estimator
// builds them: interpolated samples at the frame times, the raw ones between,
// zero linearization biases (the estimator's state before initialization).
#pragma once

#include <memory>
#include <vector>

#include "e2vins/common/config.h"
#include "e2vins/common/types.h"
#include "e2vins/estimator/imu_preintegration.h"

namespace e2vins {
namespace init_sim {

// One entry per frame; entry k integrates frame k-1 -> k (entry 0 is null).
// frame_times are camera times: the IMU is read at t + config.td.
std::vector<std::shared_ptr<ImuPreintegration>> preintegrateWindow(const std::vector<double>& frame_times,
                                                                   const std::vector<ImuSample>& imu,
                                                                   const Config& config);

}  // namespace init_sim
}  // namespace e2vins
