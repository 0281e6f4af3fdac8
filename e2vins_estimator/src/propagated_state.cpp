#include "e2vins/estimator/propagated_state.h"

#include "e2vins/estimator/so3.h"

namespace e2vins {

void PropagatedState::clear() {
  t_ = 0.0;
  p_.setZero();
  v_.setZero();
  ba_.setZero();
  bg_.setZero();
  q_.setIdentity();
  imu_ = ImuSample();
  valid_ = false;
}

void PropagatedState::restartFrom(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                                  const Eigen::Vector3d& v, const Eigen::Vector3d& ba, const Eigen::Vector3d& bg,
                                  const ImuSample& imu) {
  t_ = t;
  p_ = p;
  q_ = q;
  v_ = v;
  ba_ = ba;
  bg_ = bg;
  imu_ = imu;
  valid_ = true;
}

void PropagatedState::propagate(const ImuSample& s, const Eigen::Vector3d& gravity) {
  if (!valid_ || s.t <= imu_.t) return;
  const double dt = s.t - imu_.t;
  const Eigen::Vector3d w = 0.5 * (imu_.gyr + s.gyr) - bg_;
  const Eigen::Quaterniond q1 = (q_ * so3::exp(w * dt)).normalized();
  const Eigen::Vector3d a0 = q_ * (imu_.acc - ba_) - gravity;
  const Eigen::Vector3d a1 = q1 * (s.acc - ba_) - gravity;
  const Eigen::Vector3d a = 0.5 * (a0 + a1);
  p_ += v_ * dt + 0.5 * a * dt * dt;
  v_ += a * dt;
  q_ = q1;
  t_ = s.t;
  imu_ = s;
}

}  // namespace e2vins
