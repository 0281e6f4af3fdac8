#include "e2vins/sim/exposure.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace e2vins {
namespace sim {

double Exposure::gain(double t) const {
  double g = 1.0;
  for (const GainStep& s : steps) {
    if (t < s.t) break;
    if (t >= s.t + s.ramp) {
      g = s.to;
      continue;
    }
    return s.from + (s.to - s.from) * 0.5 * (1.0 - std::cos(M_PI * (t - s.t) / s.ramp));
  }
  return g;
}

std::vector<double> Exposure::sampleOffsets(double blur_px) const {
  if (time <= 0.0 || blur_px < 1.0) return {0.0};
  int n = std::min(kMaxBlurSamples, 1 + static_cast<int>(std::ceil(0.5 * blur_px)));
  if (n % 2 == 0) ++n;
  std::vector<double> offsets;
  for (int j = 0; j < n; ++j) offsets.push_back(time * (static_cast<double>(j) / (n - 1) - 0.5));
  return offsets;
}

double blurPixels(const BodyState& body, double exposure, double focal) {
  return (body.omega.norm() + body.v.norm() / 4.0) * exposure * focal;
}

Exposure drawExposure(uint64_t seed, double duration) {
  std::mt19937_64 rng(seed * 0xC2B2AE3D27D4EB4Full + 0x165667B19E3779F9ull);
  auto uniform = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Exposure e;
  e.time = uniform(0.002, 0.012);
  double gain = 1.0;
  for (double t = 2.0 + uniform(0.0, 3.0); t < duration; t += uniform(3.0, 8.0)) {
    GainStep s;
    s.t = t;
    s.ramp = uniform(0.15, 0.5);
    s.from = gain;
    s.to = gain = std::exp(uniform(std::log(0.6), std::log(1.5)));
    e.steps.push_back(s);
  }
  return e;
}

}  // namespace sim
}  // namespace e2vins
