// On-manifold IMU preintegration between two keyframes (midpoint rule), with
// covariance propagation and first-order bias Jacobians.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/common/config.h"
#include "e2vins/common/types.h"

namespace e2vins {

// IMU noise in one of two conventions.
// Continuous densities (Kalibr): over a step dt the averaged accelerometer
// (gyroscope) noise has variance acc_n^2 / dt and the biases walk by
// acc_w^2 * dt, independent of the IMU rate.
// Per sample (VINS-Fusion's discrete propagation): each of the step's two
// samples carries noise of variance acc_n^2, so their average has acc_n^2 / 2,
// and a step moves the bias by a variance of (acc_w * dt)^2.
struct ImuNoise {
  double acc_n = 0.1, gyr_n = 0.01;   // white noise
  double acc_w = 0.001, gyr_w = 1e-4; // bias random walk
  bool per_sample = false;
};

// The noise a config states, in the convention it states it in.
ImuNoise imuNoiseOf(const Config& config);

// Error-state order used for the 15x15 covariance and Jacobian:
//   [0:3) dp, [3:6) dq (rotation vector), [6:9) dv, [9:12) dba, [12:15) dbg
enum PreintegrationIndex { kP = 0, kQ = 3, kV = 6, kBa = 9, kBg = 12 };

class ImuPreintegration {
 public:
  using Matrix15 = Eigen::Matrix<double, 15, 15>;

  ImuPreintegration(const ImuSample& first, const Eigen::Vector3d& ba, const Eigen::Vector3d& bg,
                    const ImuNoise& noise);

  // Appends a sample (t must not go backwards; equal t is ignored). Returns
  // false (sample dropped) for a backwards or non-finite sample.
  bool push(const ImuSample& sample);
  // Re-integrates every stored sample with new linearization biases.
  void repropagate(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg);

  double sumDt() const { return sum_dt_; }
  const Eigen::Vector3d& deltaP() const { return delta_p_; }
  const Eigen::Quaterniond& deltaQ() const { return delta_q_; }
  const Eigen::Vector3d& deltaV() const { return delta_v_; }
  const Eigen::Vector3d& linearizedBa() const { return ba_; }
  const Eigen::Vector3d& linearizedBg() const { return bg_; }
  const Matrix15& jacobian() const { return jacobian_; }      // d(state at end)/d(error at start, biases)
  const Matrix15& covariance() const { return covariance_; }
  const std::vector<ImuSample>& samples() const { return samples_; }
  const ImuNoise& noise() const { return noise_; }
  double startTime() const { return samples_.front().t; }
  double endTime() const { return samples_.back().t; }

  // First-order bias-corrected deltas for biases (ba, bg).
  Eigen::Vector3d correctedDeltaP(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) const;
  Eigen::Quaterniond correctedDeltaQ(const Eigen::Vector3d& bg) const;
  Eigen::Vector3d correctedDeltaV(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) const;

  // 15-vector residual [rp, rq, rv, rba, rbg] between states i and j (world
  // frame, gravity vector g_world, e.g. (0, 0, 9.81) pointing up: a = R (f) - g).
  Eigen::Matrix<double, 15, 1> residual(const Eigen::Vector3d& pi, const Eigen::Quaterniond& qi,
                                        const Eigen::Vector3d& vi, const Eigen::Vector3d& bai,
                                        const Eigen::Vector3d& bgi, const Eigen::Vector3d& pj,
                                        const Eigen::Quaterniond& qj, const Eigen::Vector3d& vj,
                                        const Eigen::Vector3d& baj, const Eigen::Vector3d& bgj,
                                        const Eigen::Vector3d& gravity) const;

  // Predicts the state at the end of the interval from the state at its start
  // (bias-corrected deltas, biases held constant).
  void predict(const Eigen::Vector3d& pi, const Eigen::Quaterniond& qi, const Eigen::Vector3d& vi,
               const Eigen::Vector3d& ba, const Eigen::Vector3d& bg, const Eigen::Vector3d& gravity,
               Eigen::Vector3d* pj, Eigen::Quaterniond* qj, Eigen::Vector3d* vj) const;

 private:
  void integrate(const ImuSample& a, const ImuSample& b);
  void reset(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg);

  ImuNoise noise_;
  Eigen::Vector3d ba_, bg_;
  std::vector<ImuSample> samples_;
  double sum_dt_ = 0.0;
  Eigen::Vector3d delta_p_, delta_v_;
  Eigen::Quaterniond delta_q_;
  Matrix15 jacobian_, covariance_;
};

}  // namespace e2vins
