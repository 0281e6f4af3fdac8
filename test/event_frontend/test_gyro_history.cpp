#include <cmath>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "e2vins/event_frontend/gyro_history.h"

namespace e2vins {
namespace {

double angleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

Eigen::Matrix3d expSO3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  return a < 1e-15 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// 1 s of 200 Hz samples from t = 10 s at a constant rate plus bias.
GyroHistory constantRateHistory(const Eigen::Vector3d& rate, const Eigen::Vector3d& bias) {
  GyroHistory gyro;
  for (int i = 0; i <= 200; ++i) {
    ImuSample s;
    s.t = 10.0 + i * 0.005;
    s.gyr = rate + bias;
    gyro.add(s);
  }
  return gyro;
}

TEST(GyroHistory, ConstantRateGivesExactBinRotations) {
  const Eigen::Vector3d rate(0.5, -1.2, 0.8), bias(0.01, 0.02, -0.03);
  const GyroHistory gyro = constantRateHistory(rate, bias);
  std::vector<Eigen::Matrix3d> R;
  const double t0 = 10.3, t1 = 10.33;
  ASSERT_TRUE(gyro.rotationsToEnd(t0, t1, 60, bias, &R));
  ASSERT_EQ(R.size(), 60u);
  for (int i = 0; i < 60; ++i) {
    const double c = t0 + (i + 0.5) * (t1 - t0) / 60;
    EXPECT_LT(angleBetween(R[i], expSO3(rate * (c - t1))), 1e-9) << i;
  }
}

TEST(GyroHistory, VaryingRateMatchesFineIntegration) {
  // rate(t) linear in t: the interpolated midpoint steps converge to it.
  auto rate = [](double t) { return Eigen::Vector3d(2.0 * t, -1.0 + 3.0 * t, 0.5); };
  GyroHistory gyro;
  for (int i = 0; i <= 100; ++i) {
    ImuSample s;
    s.t = i * 0.0025;
    s.gyr = rate(s.t);
    gyro.add(s);
  }
  std::vector<Eigen::Matrix3d> R;
  const double t0 = 0.1, t1 = 0.13;
  ASSERT_TRUE(gyro.rotationsToEnd(t0, t1, 10, Eigen::Vector3d::Zero(), &R));
  for (int i = 0; i < 10; ++i) {
    const double c = t0 + (i + 0.5) * 0.003;
    // Reference: R(t1 <- c) = Q(t1)^T Q(c) with 20000 tiny steps from c.
    Eigen::Matrix3d q = Eigen::Matrix3d::Identity();
    const int n = 20000;
    const double h = (t1 - c) / n;
    for (int k = 0; k < n; ++k) q = q * expSO3(rate(c + (k + 0.5) * h) * h);
    EXPECT_LT(angleBetween(R[i], q.transpose()), 1e-7) << i;
  }
}

// R(t1 <- t0) over a frame interval: exact for a constant rate, and within
// the midpoint rule's error for a varying one.
TEST(GyroHistory, RotationBetweenTwoTimes) {
  const Eigen::Vector3d rate(0.5, -1.2, 0.8), bias(0.01, 0.02, -0.03);
  const GyroHistory constant = constantRateHistory(rate, bias);
  Eigen::Matrix3d R;
  ASSERT_TRUE(constant.rotationBetween(10.2, 10.3, bias, &R));
  EXPECT_LT(angleBetween(R, expSO3(-rate * 0.1)), 1e-9);
  EXPECT_FALSE(constant.rotationBetween(10.9, 11.5, bias, &R));

  auto varying = [](double t) { return Eigen::Vector3d(2.0 * t, -1.0 + 3.0 * t, 0.5 + t * t); };
  GyroHistory gyro;
  for (int i = 0; i <= 100; ++i) {
    ImuSample s;
    s.t = i * 0.0025;
    s.gyr = varying(s.t);
    gyro.add(s);
  }
  ASSERT_TRUE(gyro.rotationBetween(0.1, 0.2, Eigen::Vector3d::Zero(), &R));
  Eigen::Matrix3d q = Eigen::Matrix3d::Identity();
  const int n = 20000;
  const double h = 0.1 / n;
  for (int k = 0; k < n; ++k) q = q * expSO3(varying(0.1 + (k + 0.5) * h) * h);
  // The rate is interpolated linearly between samples: t^2 costs ~1e-7 rad.
  EXPECT_LT(angleBetween(R, q.transpose()), 1e-6);
}

TEST(GyroHistory, WindowNotCoveredIsReported) {
  GyroHistory gyro(2.0, 0.02);
  std::vector<Eigen::Matrix3d> R;
  EXPECT_FALSE(gyro.rotationsToEnd(0.0, 0.03, 10, Eigen::Vector3d::Zero(), &R));
  for (int i = 0; i <= 10; ++i) {
    ImuSample s;
    s.t = i * 0.005;
    gyro.add(s);
  }
  EXPECT_TRUE(gyro.rotationsToEnd(0.03, 0.06, 10, Eigen::Vector3d::Zero(), &R));   // 10 ms extrapolated
  EXPECT_FALSE(gyro.rotationsToEnd(0.05, 0.08, 10, Eigen::Vector3d::Zero(), &R));  // 30 ms
  ImuSample back;
  back.t = 0.01;
  gyro.add(back);
  EXPECT_EQ(gyro.rejected(), 1u);
}

}  // namespace
}  // namespace e2vins
