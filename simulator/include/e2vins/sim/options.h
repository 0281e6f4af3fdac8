// Command line of e2vins_sim, parsed without ROS so tests can use it.
#pragma once

#include <cstdint>
#include <string>

#include "e2vins/common/config.h"
#include "e2vins/sim/imu_synth.h"
#include "e2vins/sim/layout.h"
#include "e2vins/sim/profile.h"
#include "e2vins/sim/scenario.h"
#include "e2vins/sim/scene.h"
#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace sim {

struct SimOptions {
  LayoutKind layout = LayoutKind::kEcmd;
  DynamicLevel level = DynamicLevel::kNone;
  uint64_t seed = 0;
  double duration = 0.0;  // s
  std::string out_dir;
  MotionKind motion = MotionKind::kStreet;  // kHandheld with --profile handheld
  Profile profile = Profile::kCar;
  HandheldOverrides handheld;  // --profile handheld only
  Scenario scenario = Scenario::kStreet;
  bool imu_noise_free = false;
  bool events = true;
  bool stereo = false;  // also render cam1 (Layout::body_T_cam1) at every frame
  int threads = 2;
  double event_sample_rate = 500.0;  // Hz of log-intensity renderings (multiple of the frame rate)
  int64_t start_time = 1600000000;   // s: bag clock at sequence time 0
  ImuNoise imu;
  EventSynthesisConfig events_config = defaultSimEventConfig();

  static EventSynthesisConfig defaultSimEventConfig();
};

std::string simUsage();  // one line, also quoted by argument errors
std::string simHelp();   // --help: the usage and what the less obvious options do

// Returns false with a one-line *error naming the bad argument.
// Sets *help when --help was given (then nothing else is required).
bool parseSimOptions(int argc, const char* const* argv, SimOptions* options, bool* help, std::string* error);

}  // namespace sim
}  // namespace e2vins
