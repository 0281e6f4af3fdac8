// The IMU noise a user writes into a config: rarely the sensor's own. The
// handheld profile states it off by a factor (the same for all four sigmas)
// and in either convention the estimator reads (common/config.h).
#pragma once

#include "e2vins/common/config.h"
#include "e2vins/sim/imu_synth.h"

namespace e2vins {
namespace sim {

struct ImuNoiseStatement {
  double factor = 1.0;  // stated sigma / true sigma
  ImuNoiseConvention convention = ImuNoiseConvention::kContinuous;
};

// Factor log-uniform in x0.05..x20, convention continuous or per_sample (half each).
ImuNoiseStatement drawImuNoiseStatement(uint64_t seed);

struct StatedImuNoise {
  double acc_n, gyr_n, acc_w, gyr_w;
};

// The four values for the config. Continuous: the densities the simulator
// draws (white sigma per sample = n / sqrt(dt), bias step = w * sqrt(dt)).
// Per sample, as VINS-Fusion reads them at the nominal rate (dt = 1 / rate):
// n * sqrt(2 / dt) and w / sqrt(dt), which give the estimator the same
// variances (its preintegration uses n^2 / 2 and w^2 dt^2 per step then).
StatedImuNoise statedImuNoise(const ImuNoise& truth, const ImuNoiseStatement& statement);

const char* toString(ImuNoiseConvention convention);
bool parseImuNoiseConvention(const std::string& text, ImuNoiseConvention* convention);

}  // namespace sim
}  // namespace e2vins
