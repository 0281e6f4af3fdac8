// Smooth analytic body trajectories: position and Euler angles are sums of
// sines, so velocity, acceleration and angular rate are exact (no finite
// differences), which lets the IMU be synthesized without discretization error.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace e2vins {
namespace sim {

enum class MotionKind { kStreet, kRotation };

// Full kinematic state of the body (IMU) frame in the world frame (z up).
struct BodyState {
  double t = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();      // world frame
  Eigen::Vector3d a = Eigen::Vector3d::Zero();      // world frame, kinematic
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // world <- body
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  // body frame angular rate
};

// f(t) = sum_k A_k sin(w_k t + phi_k) with exact derivatives.
struct SineSum {
  std::array<double, 2> amp{}, freq{}, phase{};
  double value(double t) const;
  double rate(double t) const;
  double accel(double t) const;
};

class Trajectory {
 public:
  // body_nominal: world <- body attitude when all Euler angles are zero
  // (e.g. a z-down body frame for the VIODE layout). The seed varies phases.
  Trajectory(MotionKind kind, const Eigen::Matrix3d& body_nominal, uint64_t seed);

  BodyState at(double t) const;
  MotionKind kind() const { return kind_; }
  // Mean forward speed along the street (0 for the rotation motion).
  double meanSpeed() const { return mean_speed_; }

 private:
  MotionKind kind_;
  Eigen::Matrix3d body_nominal_;
  double mean_speed_ = 0.0;
  double height_ = 1.5;
  SineSum x_, y_, z_, yaw_, pitch_, roll_;
};

}  // namespace sim
}  // namespace e2vins
