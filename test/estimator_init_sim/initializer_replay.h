// Runs the initializer (initializeMonocularVio) on the window the estimator
// initialized on, with the inputs the estimator gives it: the tracked
// features of those frames and preintegrations of the same IMU. The
// estimator only shows its window after the first visual-inertial solve has
// moved it; this is the initializer's own result.
#pragma once

#include <string>
#include <vector>

#include "e2vins/common/config.h"
#include "e2vins/common/types.h"

namespace e2vins {
namespace init_sim {

struct InitializerReplay {
  bool ok = false;
  std::string reason;              // why the initializer failed
  std::vector<TimedPose> window;   // metric body poses, gravity-aligned world
  double sfm_rms_px = 0.0;         // reprojection rms of the window SfM, pixels
};

InitializerReplay replayInitializer(const std::vector<FeatureFrame>& frames, const std::vector<ImuSample>& imu,
                                    const Config& config);

}  // namespace init_sim
}  // namespace e2vins
