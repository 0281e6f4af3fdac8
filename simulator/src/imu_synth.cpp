#include "e2vins/sim/imu_synth.h"

#include <cmath>

namespace e2vins {
namespace sim {

ImuSynthesizer::ImuSynthesizer(const ImuNoise& noise, uint64_t seed, bool noise_free)
    : noise_(noise), noise_free_(noise_free), rng_(seed * 6364136223846793005ull + 1442695040888963407ull) {
  if (!noise_free_) {
    acc_bias_ = noise_.acc_bias0_sigma * gaussian3();
    gyr_bias_ = noise_.gyr_bias0_sigma * gaussian3();
  }
}

Eigen::Vector3d ImuSynthesizer::gaussian3() {
  const double a = normal_(rng_), b = normal_(rng_), c = normal_(rng_);
  return Eigen::Vector3d(a, b, c);
}

Eigen::Vector3d ImuSynthesizer::specificForce(const BodyState& truth, double g_norm) {
  return truth.q.conjugate() * (truth.a + Eigen::Vector3d(0.0, 0.0, g_norm));
}

ImuSample ImuSynthesizer::measure(const BodyState& truth) { return measure(truth, 1.0 / noise_.rate); }

ImuSample ImuSynthesizer::measure(const BodyState& truth, double dt) {
  ImuSample s;
  s.t = truth.t;
  s.acc = specificForce(truth, noise_.g_norm);
  s.gyr = truth.omega;
  if (noise_free_) return s;
  s.acc += acc_bias_ + noise_.acc_n / std::sqrt(dt) * gaussian3();
  s.gyr += gyr_bias_ + noise_.gyr_n / std::sqrt(dt) * gaussian3();
  acc_bias_ += noise_.acc_w * std::sqrt(dt) * gaussian3();
  gyr_bias_ += noise_.gyr_w * std::sqrt(dt) * gaussian3();
  return s;
}

}  // namespace sim
}  // namespace e2vins
