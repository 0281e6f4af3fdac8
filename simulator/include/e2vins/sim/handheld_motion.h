// A camera carried by a walking person: forward progress at a per-seed speed
// with step bob and stride sway on a clock that pauses (StopSchedule, built
// from TimeWarp stops), plus look-around yaw turns and hand tremor on the
// true clock (one looks around, and a hand held still trembles, while
// standing). Every term is an analytic
// C2 function with exact derivatives, so the IMU synthesized from it is exact.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace sim {

// f(t) = sum_k amp_k sin(freq_k t + phase_k), freq in rad/s.
struct SineSeries {
  struct Term {
    double amp, freq, phase;
  };
  std::vector<Term> terms;
  double value(double t) const;
  double rate(double t) const;
  double accel(double t) const;
};

// Several standstills, each a TimeWarp in real time. Their windows
// [t_stop - ramp, resumeTime() + ramp] must not overlap; then the clock is
// t minus the time each stop has held back so far.
struct StopSchedule {
  std::vector<TimeWarp> stops;  // sorted by t_stop
  double tau(double t) const;
  double rate(double t) const;
  double rateDot(double t) const;
  bool stoppedAt(double t) const;  // inside some stop's wait
};

// A look-around: yaw eases from 0 to `angle` over `turn` s (quintic
// smoothstep: rate and its derivative vanish at both ends), holds for `hold`
// s, and eases back over `turn` s.
struct LookAround {
  double start = 0.0, angle = 0.0, turn = 1.0, hold = 0.0;
  double value(double t) const;
  double rate(double t) const;
  double peakRate() const { return 1.875 * std::abs(angle) / turn; }  // max of the smoothstep's slope
  double end() const { return start + 2.0 * turn + hold; }
};

// Everything the walk is made of (drawn by drawWalk, or set by a test).
struct WalkParams {
  double speed = 1.0;       // m/s forward (world +x) while walking
  double step_freq = 1.75;  // Hz: vertical bob and forward surge
  double bob_amp = 0.025;   // m
  double sway_amp = 0.02;   // m lateral, at half the step frequency (one stride)
  double height = 1.4;      // m above the ground
  double pitch_offset = 0.1;  // rad, nose down: a phone held in front of the chest
  double tremor_rms = 0.001;  // rad per axis, 4-10 Hz
  StopSchedule stops;       // the first one holds the start
  std::vector<LookAround> turns;
  uint64_t phase_seed = 0;  // phases of every oscillation
};

// Draws a walk for a sequence of `duration` s: speed 0.5-1.5 m/s, steps at
// 1.5-2 Hz with 1.5-3.5 cm of bob, a 1-3 s standstill at the start, 1-4 s
// pauses every 8-16 s of walking, look-arounds of 30-100 deg at peak rates of
// 60-120 deg/s every 3-9 s, tremor of 0.02-0.08 deg RMS per axis
// (4-10 Hz).
WalkParams drawWalk(uint64_t seed, double duration);

class HandheldMotion {
 public:
  explicit HandheldMotion(const WalkParams& params);

  // State of a forward-left-up body frame (x forward at zero yaw, z up).
  BodyState at(double t) const;
  const WalkParams& params() const { return params_; }

 private:
  WalkParams params_;
  SineSeries surge_, wander_y_, sway_, bob_;             // position, on the walking clock
  SineSeries yaw_, pitch_, roll_;                        // attitude, on the walking clock
  SineSeries tremor_yaw_, tremor_pitch_, tremor_roll_;   // on the real clock
};

}  // namespace sim
}  // namespace e2vins
