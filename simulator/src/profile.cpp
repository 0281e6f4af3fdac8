#include "e2vins/sim/profile.h"

#include <random>

namespace e2vins {
namespace sim {

const char* toString(Profile profile) { return profile == Profile::kCar ? "car" : "handheld"; }

bool parseProfile(const std::string& text, Profile* profile) {
  if (text == "car") {
    *profile = Profile::kCar;
  } else if (text == "handheld") {
    *profile = Profile::kHandheld;
  } else {
    return false;
  }
  return true;
}

HandheldSettings drawHandheldSettings(uint64_t seed, double duration, const HandheldOverrides& o) {
  HandheldSettings s;
  s.walk = drawWalk(seed, duration);
  s.clock = drawSensorClock(seed);
  if (o.ideal_timing) {
    const SensorClock drawn = s.clock;
    s.clock = SensorClock();
    s.clock.first_frame = drawn.first_frame;
    s.clock.seed = drawn.seed;
  }
  if (o.td) s.clock.td = *o.td;
  s.imu_statement = drawImuNoiseStatement(seed);
  if (o.imu_noise_factor) s.imu_statement.factor = *o.imu_noise_factor;
  if (o.imu_noise_convention) s.imu_statement.convention = *o.imu_noise_convention;
  std::mt19937_64 rng(seed * 0x94D049BB133111EBull + 0xBF58476D1CE4E5B9ull);
  s.readout = o.readout ? *o.readout : std::uniform_real_distribution<double>(0.010, 0.030)(rng);
  s.rolling_shutter_known = o.rolling_shutter_known;
  s.exposure = drawExposure(seed, duration);
  if (o.exposure_time) s.exposure.time = *o.exposure_time;
  if (!o.auto_exposure) s.exposure.steps.clear();
  return s;
}

}  // namespace sim
}  // namespace e2vins
