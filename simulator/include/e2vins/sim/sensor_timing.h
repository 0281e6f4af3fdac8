// When the camera exposes and what it stamps, and when the IMU samples: the
// clock faults of a handheld recording (a camera-IMU offset, jittered stamps,
// dropped frames, a wandering frame rate, irregular IMU spacing). The car
// profile has none of them (SensorClock's defaults).
#pragma once

#include <cstdint>
#include <vector>

namespace e2vins {
namespace sim {

struct SensorClock {
  // VINS-Fusion's td: a frame's IMU-clock time is its stamp + td, so the
  // camera stamps a frame exposed at t (its middle row) with t - td (+ jitter).
  double td = 0.0;
  double stamp_jitter = 0.0;  // s: sigma of the Gaussian error of each stamp (clipped at 3 sigma)
  double drop_rate = 0.0;     // probability that a frame never arrives
  double rate_scale = 1.0;    // true frame rate / the layout's nominal one
  double rate_wobble = 0.0;   // relative amplitude of a slow sinusoidal change of the frame rate
  double wobble_period = 10.0, wobble_phase = 0.0;  // s, rad
  double first_frame = 0.0;   // s: true time of frame 0 (keeps every stamp >= 0)
  double imu_jitter = 0.0;    // each IMU interval is the nominal one times 1 + U[-imu_jitter, imu_jitter]
  uint64_t seed = 0;          // stamp jitter, drops and IMU intervals
  bool ideal() const;         // no fault at all
};

// Offset in -60..+60 ms, stamp jitter 1-3 ms, 1-5 % of frames dropped, frame
// rate 3 % off nominal with a 0-5 % wobble over 5-15 s, IMU intervals +-5-20 %.
SensorClock drawSensorClock(uint64_t seed);

struct FrameTime {
  long index = 0;        // the camera's frame number (dropped frames count)
  double t = 0.0;        // true exposure time (middle row, IMU clock, sequence time)
  double stamp = 0.0;    // what the camera writes (camera clock)
  bool dropped = false;  // never delivered
};

// Every frame whose exposure (t +- half_readout) lies in [0, duration].
std::vector<FrameTime> frameTimes(const SensorClock& clock, double frame_rate, double duration, double half_readout);
// IMU sample times from 0 while <= duration.
std::vector<double> imuTimes(const SensorClock& clock, double rate, double duration);

}  // namespace sim
}  // namespace e2vins
