#include "e2vins/sim/sensor_timing.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace e2vins {
namespace sim {

bool SensorClock::ideal() const {
  return td == 0.0 && stamp_jitter == 0.0 && drop_rate == 0.0 && rate_scale == 1.0 && rate_wobble == 0.0 &&
         imu_jitter == 0.0;
}

SensorClock drawSensorClock(uint64_t seed) {
  std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull);
  auto uniform = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  SensorClock c;
  c.td = uniform(-0.06, 0.06);
  c.stamp_jitter = uniform(0.001, 0.003);
  c.drop_rate = uniform(0.01, 0.05);
  c.rate_scale = uniform(0.97, 1.03);
  c.rate_wobble = uniform(0.0, 0.05);
  c.wobble_period = uniform(5.0, 15.0);
  c.wobble_phase = uniform(0.0, 2.0 * M_PI);
  // Late enough that the earliest stamp (0.1 - 60 ms - 3 sigma of jitter) and row stay after 0.
  c.first_frame = 0.1;
  c.imu_jitter = uniform(0.05, 0.2);
  c.seed = rng();
  return c;
}

// Jitter, drops and IMU spacing each have their own stream, so that forcing
// one of them (an option) leaves the others as the seed drew them.
std::vector<FrameTime> frameTimes(const SensorClock& clock, double frame_rate, double duration, double half_readout) {
  std::mt19937_64 jitter_rng(clock.seed * 3 + 1), drop_rng(clock.seed * 3 + 2);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<FrameTime> frames;
  double t = clock.first_frame;
  for (long k = 0; t + half_readout <= duration + 1e-9; ++k) {
    FrameTime f;
    f.index = k;
    f.t = t;
    const double jitter = std::clamp(normal(jitter_rng), -3.0, 3.0) * clock.stamp_jitter;
    f.stamp = t - clock.td + jitter;
    f.dropped = unit(drop_rng) < clock.drop_rate;
    frames.push_back(f);
    const double rate = frame_rate * clock.rate_scale *
                        (1.0 + clock.rate_wobble * std::sin(2.0 * M_PI * t / clock.wobble_period + clock.wobble_phase));
    t += 1.0 / rate;
  }
  return frames;
}

std::vector<double> imuTimes(const SensorClock& clock, double rate, double duration) {
  std::mt19937_64 rng(clock.seed * 3 + 3);
  std::uniform_real_distribution<double> spread(-clock.imu_jitter, clock.imu_jitter);
  std::vector<double> times;
  for (double t = 0.0; t <= duration + 1e-12; t += (1.0 + spread(rng)) / rate) times.push_back(t);
  return times;
}

}  // namespace sim
}  // namespace e2vins
