// IMU measurements from the exact body kinematics: angular rate and
// specific force f = R_wb^T (a - g), g = (0, 0, -g_norm), plus discrete white
// noise (n / sqrt(dt)) and a bias random walk (w * sqrt(dt)) per step.
#pragma once

#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "e2vins/common/types.h"
#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace sim {

struct ImuNoise {
  double acc_n = 0.04;   // m/s^2/sqrt(Hz)
  double gyr_n = 0.004;  // rad/s/sqrt(Hz)
  double acc_w = 4e-4;   // m/s^3/sqrt(Hz)
  double gyr_w = 4e-5;   // rad/s^2/sqrt(Hz)
  double g_norm = 9.81;
  double rate = 200.0;   // Hz
  double acc_bias0_sigma = 0.03;   // initial bias spread
  double gyr_bias0_sigma = 0.003;
};

class ImuSynthesizer {
 public:
  ImuSynthesizer(const ImuNoise& noise, uint64_t seed, bool noise_free);

  // Call once per IMU time step, in order.
  ImuSample measure(const BodyState& truth);
  // The same after an interval of dt s (irregular sampling): white noise
  // n / sqrt(dt), bias step w * sqrt(dt).
  ImuSample measure(const BodyState& truth, double dt);

  // Noise-free specific force in the body frame.
  static Eigen::Vector3d specificForce(const BodyState& truth, double g_norm);

  const Eigen::Vector3d& accBias() const { return acc_bias_; }
  const Eigen::Vector3d& gyrBias() const { return gyr_bias_; }

 private:
  Eigen::Vector3d gaussian3();

  ImuNoise noise_;
  bool noise_free_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d acc_bias_ = Eigen::Vector3d::Zero(), gyr_bias_ = Eigen::Vector3d::Zero();
};

}  // namespace sim
}  // namespace e2vins
