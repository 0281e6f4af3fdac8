#include "e2vins/sim/imu_noise_statement.h"

#include <cmath>
#include <random>

namespace e2vins {
namespace sim {

ImuNoiseStatement drawImuNoiseStatement(uint64_t seed) {
  std::mt19937_64 rng(seed * 0xA0761D6478BD642Full + 0xE7037ED1A0B428DBull);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ImuNoiseStatement s;
  s.factor = std::exp(std::log(0.05) + unit(rng) * (std::log(20.0) - std::log(0.05)));
  s.convention = unit(rng) < 0.5 ? ImuNoiseConvention::kContinuous : ImuNoiseConvention::kPerSample;
  return s;
}

StatedImuNoise statedImuNoise(const ImuNoise& truth, const ImuNoiseStatement& s) {
  StatedImuNoise out{s.factor * truth.acc_n, s.factor * truth.gyr_n, s.factor * truth.acc_w, s.factor * truth.gyr_w};
  if (s.convention == ImuNoiseConvention::kPerSample) {
    const double white = std::sqrt(2.0 * truth.rate), walk = std::sqrt(truth.rate);
    out.acc_n *= white;
    out.gyr_n *= white;
    out.acc_w *= walk;
    out.gyr_w *= walk;
  }
  return out;
}

const char* toString(ImuNoiseConvention convention) {
  return convention == ImuNoiseConvention::kPerSample ? "per_sample" : "continuous";
}

bool parseImuNoiseConvention(const std::string& text, ImuNoiseConvention* convention) {
  if (text == "per_sample") {
    *convention = ImuNoiseConvention::kPerSample;
  } else if (text == "continuous") {
    *convention = ImuNoiseConvention::kContinuous;
  } else {
    return false;
  }
  return true;
}

}  // namespace sim
}  // namespace e2vins
