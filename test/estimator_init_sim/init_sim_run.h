// Runs the KLT tracker and the estimator on a few seconds of simulator data
// held in memory, up to the first initialized window.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "e2vins/common/config.h"
#include "e2vins/common/types.h"
#include "e2vins/sim/options.h"
#include "e2vins/sim/sequence.h"

namespace e2vins {
namespace init_sim {

struct Recording {
  std::vector<ImuSample> imu;
  std::vector<double> frame_times;
  std::vector<cv::Mat> frames;  // gray
  double motion_start = -1.0;   // first IMU time the true speed exceeds kMovingSpeed
};

constexpr double kMovingSpeed = 0.1;  // m/s

// Renders the whole sequence of gen into memory.
Recording record(sim::SequenceGenerator* gen);

// The estimator config the simulator writes for gen (true calibration and
// IMU noise), loaded through the ordinary loader.
Config simConfig(const sim::SequenceGenerator& gen);

struct InitOutcome {
  bool initialized = false;
  double init_time = -1.0;             // sequence time of the initializing frame
  std::vector<FeatureFrame> aligned_frames;  // the window the initializer aligned, as tracked
  std::vector<TimedPose> window;       // the window output after the first solve and slide
  std::vector<std::string> resets;     // failure resets before that frame
  std::string last_init_message;       // why the last failed initialization failed
};

InitOutcome runUntilInitialized(const Recording& recording, const Config& config);

}  // namespace init_sim
}  // namespace e2vins
