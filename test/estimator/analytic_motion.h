// Test helper: a smooth analytic body motion (sinusoidal position and ZYX
// Euler angles) with exact velocity, body rates and specific force.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/common/types.h"

namespace e2vins_test {

struct MotionState {
  Eigen::Vector3d p, v, a;   // world
  Eigen::Quaterniond q;      // body -> world
  Eigen::Vector3d omega_b;   // body rates
};

class AnalyticMotion {
 public:
  // rest_s > 0: the body stands still until rest_s, then starts over a 1 s
  // ramp (a C1 time warp of the same motion, so velocity, acceleration and
  // rates stay exact derivatives of the poses).
  explicit AnalyticMotion(double g_norm = 9.81, double rest_s = 0.0) : g_(0, 0, g_norm), rest_s_(rest_s) {}

  MotionState at(double t) const {
    if (rest_s_ <= 0.0) return unwarped(t);
    const double ramp = 1.0, x = std::min(std::max((t - rest_s_) / ramp, 0.0), 1.0);
    const double rate = x * x * (3.0 - 2.0 * x), rate_dot = 6.0 * x * (1.0 - x) / ramp;
    const double s = t - rest_s_ >= ramp ? ramp / 2.0 + (t - rest_s_ - ramp) : ramp * (x * x * x - x * x * x * x / 2.0);
    MotionState m = unwarped(s);
    m.a = m.a * rate * rate + m.v * rate_dot;
    m.v *= rate;
    m.omega_b *= rate;
    return m;
  }

 private:
  MotionState unwarped(double t) const {
    MotionState s;
    const Eigen::Vector3d A(2.0, 1.5, 0.5), W(0.9, 1.3, 1.7), P(0.0, 0.5, 1.0);
    for (int k = 0; k < 3; ++k) {
      const double arg = W[k] * t + P[k];
      s.p[k] = A[k] * std::sin(arg);
      s.v[k] = A[k] * W[k] * std::cos(arg);
      s.a[k] = -A[k] * W[k] * W[k] * std::sin(arg);
    }
    // Euler angles (roll phi, pitch theta, yaw psi) and their rates.
    const double phi = 0.3 * std::sin(1.1 * t), dphi = 0.33 * std::cos(1.1 * t);
    const double th = 0.2 * std::cos(0.7 * t), dth = -0.14 * std::sin(0.7 * t);
    const double psi = 0.5 * t + 0.4 * std::sin(0.5 * t), dpsi = 0.5 + 0.2 * std::cos(0.5 * t);
    s.q = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(th, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX());
    s.omega_b = Eigen::Vector3d(dphi - dpsi * std::sin(th),
                                dth * std::cos(phi) + dpsi * std::cos(th) * std::sin(phi),
                                -dth * std::sin(phi) + dpsi * std::cos(th) * std::cos(phi));
    return s;
  }

 public:
  // Ideal IMU reading (specific force f = R^T (a + g), world z up).
  e2vins::ImuSample imu(double t, const Eigen::Vector3d& ba = Eigen::Vector3d::Zero(),
                        const Eigen::Vector3d& bg = Eigen::Vector3d::Zero()) const {
    const MotionState s = at(t);
    e2vins::ImuSample m;
    m.t = t;
    m.acc = s.q.conjugate() * (s.a + g_) + ba;
    m.gyr = s.omega_b + bg;
    return m;
  }

  const Eigen::Vector3d& gravity() const { return g_; }

 private:
  Eigen::Vector3d g_;
  double rest_s_ = 0.0;
};

}  // namespace e2vins_test
