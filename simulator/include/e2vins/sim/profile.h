// Profiles: the car (the default: smooth drive, global shutter, ideal clocks,
// the true IMU noise in the config) or a handheld recording, which draws per
// seed what broke VIO on real phone-like data: a walk (handheld_motion.h),
// clock faults (sensor_timing.h), a misstated IMU noise
// (imu_noise_statement.h), a rolling shutter, and auto-exposure steps and
// motion blur (exposure.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "e2vins/sim/exposure.h"
#include "e2vins/sim/handheld_motion.h"
#include "e2vins/sim/imu_noise_statement.h"
#include "e2vins/sim/sensor_timing.h"

namespace e2vins {
namespace sim {

enum class Profile { kCar, kHandheld };
const char* toString(Profile profile);
bool parseProfile(const std::string& text, Profile* profile);

// What the command line forces instead of the seed's draw.
struct HandheldOverrides {
  bool ideal_timing = false;             // no clock fault at all
  std::optional<double> td;              // s
  std::optional<double> imu_noise_factor;
  std::optional<ImuNoiseConvention> imu_noise_convention;
  std::optional<double> readout;         // s; 0: global shutter
  bool rolling_shutter_known = true;     // write rolling_shutter / rolling_shutter_tr into the config
  std::optional<double> exposure_time;   // s; 0: no motion blur
  bool auto_exposure = true;             // gain steps
};

struct HandheldSettings {
  WalkParams walk;
  SensorClock clock;
  ImuNoiseStatement imu_statement;
  double readout = 0.0;  // s from the first row to the last (0: global shutter)
  bool rolling_shutter_known = true;
  Exposure exposure;
};

// Each part from its own stream of the seed, so that forcing one leaves the
// others as drawn. Readout 10-30 ms.
HandheldSettings drawHandheldSettings(uint64_t seed, double duration, const HandheldOverrides& overrides);

}  // namespace sim
}  // namespace e2vins
