// Standstill detection and the zero-velocity factor.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>

#include "e2vins/estimator/standstill.h"

namespace e2vins {
namespace {

// 0.1 s of 200 Hz samples at rest (gravity up, a gyro bias) plus a rotation rate.
ImuPreintegration interval(const Eigen::Vector3d& rate, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.05);  // rad/s per sample: white noise averages out
  const Eigen::Vector3d bias(0.01, -0.02, 0.005);
  auto sample = [&](int k) {
    ImuSample s;
    s.t = 5.0 + 0.005 * k;
    s.acc = Eigen::Vector3d(0.0, 0.0, 9.81);
    s.gyr = rate + bias + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    return s;
  };
  ImuPreintegration pre(sample(0), Eigen::Vector3d::Zero(), bias, ImuNoise());
  for (int k = 1; k <= 20; ++k) pre.push(sample(k));
  return pre;
}

TEST(Standstill, NeedsBothTheGyroscopeAndStillTracks) {
  const Eigen::Vector3d bias(0.01, -0.02, 0.005);
  const ImuPreintegration rest = interval(Eigen::Vector3d::Zero(), 1);
  const ImuPreintegration turning = interval(Eigen::Vector3d(0.0, 0.0, 0.3), 2);
  // A bus covering 60 % of the tracks moves (60 px/s); the static 40 % do not (1 px/s of noise).
  std::vector<double> bus_crossing(60, 60.0), all_moving(100, 25.0);
  bus_crossing.insert(bus_crossing.end(), 40, 1.0);
  EXPECT_TRUE(isStandstill(rest, bias, bus_crossing));
  EXPECT_FALSE(isStandstill(rest, bias, all_moving));     // driving straight: the gyro alone is not enough
  EXPECT_FALSE(isStandstill(turning, bias, bus_crossing));  // turning on the spot is not standing still
  EXPECT_FALSE(isStandstill(rest, bias, std::vector<double>(5, 0.0)));  // too few tracks to tell
}

TEST(Standstill, ZeroVelocityFactorResidualAndJacobian) {
  const ZeroVelocityFactor factor(0.02);
  double sb[9] = {0.1, -0.2, 0.05, 1, 2, 3, 4, 5, 6};
  const double* params[1] = {sb};
  double r[3];
  double J[27];
  double* jac[1] = {J};
  ASSERT_TRUE(factor.Evaluate(params, r, jac));
  EXPECT_NEAR(r[0], 5.0, 1e-12);
  EXPECT_NEAR(r[1], -10.0, 1e-12);
  EXPECT_NEAR(r[2], 2.5, 1e-12);
  // Against central differences.
  for (int j = 0; j < 9; ++j) {
    double plus[9], minus[9];
    std::copy(sb, sb + 9, plus);
    std::copy(sb, sb + 9, minus);
    plus[j] += 1e-6;
    minus[j] -= 1e-6;
    double rp[3], rm[3];
    const double* pp[1] = {plus};
    const double* pm[1] = {minus};
    factor.Evaluate(pp, rp, nullptr);
    factor.Evaluate(pm, rm, nullptr);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(J[i * 9 + j], (rp[i] - rm[i]) / 2e-6, 1e-6) << i << "," << j;
  }
}

}  // namespace
}  // namespace e2vins
