// A synthetic initialization window built from an analytic trajectory:
// exact IMU samples from the derivatives, landmarks projected to cam0
// normalized coordinates with optional pixel noise.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/estimator/initialization.h"

namespace e2vins::test {

struct WindowSpec {
  int num_frames = 11;
  double frame_rate = 10.0;       // Hz
  int imu_per_frame = 20;         // 200 Hz
  int num_landmarks = 200;
  double pixel_noise = 0.5;       // px at f = 460, standard deviation
  bool translate = true;          // false: pure rotation about a fixed point
  bool sway = true;               // false: straight at constant velocity (scale unobservable)
  double acc_noise = 0.0;         // m/s^2 per IMU sample, standard deviation
  double gyr_noise = 0.0;         // rad/s per IMU sample
  double rotation_amplitude = 1.0;  // multiplies the sinusoidal rotation
  Eigen::Vector3d gyro_bias = Eigen::Vector3d(0.02, -0.015, 0.01);
  unsigned seed = 7;
  // Landmarks 0 .. num_dynamic-1 move with dynamic_velocity (world): a
  // moving object whose features are consistent with each other only.
  int num_dynamic = 0;
  Eigen::Vector3d dynamic_velocity = Eigen::Vector3d(0.0, 1.5, 0.3);
  // A mover at constant velocity is indistinguishable from a static scene
  // with IMU and camera alone (Galilean invariance); one that brakes is not.
  Eigen::Vector3d dynamic_acceleration = Eigen::Vector3d::Zero();
};

struct TruthState {
  Eigen::Vector3d p, v, a;   // body in world
  Eigen::Matrix3d R;         // body to world
  Eigen::Vector3d omega;     // body angular rate, body frame
};

struct SyntheticWindow {
  std::vector<InitFrame> frames;
  std::vector<TruthState> truth;  // per frame
  std::vector<Eigen::Vector3d> landmarks;  // world at t = 0, index = feature id
  Eigen::Matrix3d R_bc;
  Eigen::Vector3d t_bc;
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, 9.81);
};

TruthState truthAt(double t, const WindowSpec& spec);
SyntheticWindow makeWindow(const WindowSpec& spec);

// Truth expressed like InitResult: origin at the first body position, yaw of
// the first body frame removed.
struct AlignedTruth {
  std::vector<Eigen::Matrix3d> R_wb;
  std::vector<Eigen::Vector3d> p_wb, v_wb;
  Eigen::Matrix3d R_aligned_from_world;
  Eigen::Vector3d origin;
};
AlignedTruth alignTruth(const SyntheticWindow& window);

double rotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace e2vins::test
