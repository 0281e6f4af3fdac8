#include "e2vins/estimator/imu_preintegration.h"

#include <cmath>

#include "e2vins/estimator/so3.h"

namespace e2vins {

namespace {
bool isFinite(const ImuSample& s) {
  return std::isfinite(s.t) && s.acc.allFinite() && s.gyr.allFinite();
}
}  // namespace

ImuNoise imuNoiseOf(const Config& config) {
  ImuNoise noise;
  noise.acc_n = config.acc_n;
  noise.gyr_n = config.gyr_n;
  noise.acc_w = config.acc_w;
  noise.gyr_w = config.gyr_w;
  noise.per_sample = config.imu_noise_convention == ImuNoiseConvention::kPerSample;
  return noise;
}

ImuPreintegration::ImuPreintegration(const ImuSample& first, const Eigen::Vector3d& ba,
                                     const Eigen::Vector3d& bg, const ImuNoise& noise)
    : noise_(noise) {
  samples_.push_back(first);
  reset(ba, bg);
}

void ImuPreintegration::reset(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) {
  ba_ = ba;
  bg_ = bg;
  sum_dt_ = 0.0;
  delta_p_.setZero();
  delta_v_.setZero();
  delta_q_.setIdentity();
  jacobian_.setIdentity();
  covariance_.setZero();
}

bool ImuPreintegration::push(const ImuSample& sample) {
  if (!isFinite(sample)) return false;
  const ImuSample& last = samples_.back();
  if (sample.t < last.t) return false;
  if (sample.t == last.t) return true;
  integrate(last, sample);
  samples_.push_back(sample);
  return true;
}

void ImuPreintegration::repropagate(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) {
  reset(ba, bg);
  for (size_t k = 1; k < samples_.size(); ++k) integrate(samples_[k - 1], samples_[k]);
}

// One midpoint step. Error state e = [dp, dtheta, dv, dba, dbg] with the
// rotation error applied on the right (dq_true = dq * Exp(dtheta)); the step
// is linearized exactly in dtheta (R_inc^T and Jr instead of I - [w]x dt).
void ImuPreintegration::integrate(const ImuSample& a, const ImuSample& b) {
  using so3::skew;
  const double dt = b.t - a.t;
  const Eigen::Vector3d w = 0.5 * (a.gyr + b.gyr) - bg_;
  const Eigen::Vector3d phi = w * dt;
  const Eigen::Quaterniond q_inc = so3::exp(phi);
  const Eigen::Quaterniond q0 = delta_q_;
  const Eigen::Quaterniond q1 = (delta_q_ * q_inc).normalized();
  const Eigen::Matrix3d R0 = q0.toRotationMatrix();
  const Eigen::Matrix3d R1 = q1.toRotationMatrix();
  const Eigen::Vector3d f0 = a.acc - ba_;
  const Eigen::Vector3d f1 = b.acc - ba_;
  const Eigen::Vector3d acc = 0.5 * (R0 * f0 + R1 * f1);

  // Linearization of this step.
  const Eigen::Matrix3d Jr = so3::rightJacobian(phi);
  const Eigen::Matrix3d R_inc_T = q_inc.toRotationMatrix().transpose();
  // d(acc)/d(dtheta), d(acc)/d(dba), d(acc)/d(dbg) (via dtheta_1).
  const Eigen::Matrix3d dacc_dth = -0.5 * (R0 * skew(f0) + R1 * skew(f1) * R_inc_T);
  const Eigen::Matrix3d dacc_dba = -0.5 * (R0 + R1);
  const Eigen::Matrix3d dacc_dbg = 0.5 * R1 * skew(f1) * Jr * dt;

  Matrix15 F = Matrix15::Identity();
  F.block<3, 3>(kP, kQ) = 0.5 * dt * dt * dacc_dth;
  F.block<3, 3>(kP, kV) = Eigen::Matrix3d::Identity() * dt;
  F.block<3, 3>(kP, kBa) = 0.5 * dt * dt * dacc_dba;
  F.block<3, 3>(kP, kBg) = 0.5 * dt * dt * dacc_dbg;
  F.block<3, 3>(kQ, kQ) = R_inc_T;
  F.block<3, 3>(kQ, kBg) = -Jr * dt;
  F.block<3, 3>(kV, kQ) = dt * dacc_dth;
  F.block<3, 3>(kV, kBa) = dt * dacc_dba;
  F.block<3, 3>(kV, kBg) = dt * dacc_dbg;

  // Noise input n = [n_acc, n_gyr, n_ba, n_bg] enters like a bias change
  // (measurement noise) or additively (random walk).
  Eigen::Matrix<double, 15, 12> G = Eigen::Matrix<double, 15, 12>::Zero();
  G.block<3, 3>(kP, 0) = 0.5 * dt * dt * dacc_dba;
  G.block<3, 3>(kP, 3) = 0.5 * dt * dt * dacc_dbg;
  G.block<3, 3>(kQ, 3) = -Jr * dt;
  G.block<3, 3>(kV, 0) = dt * dacc_dba;
  G.block<3, 3>(kV, 3) = dt * dacc_dbg;
  G.block<3, 3>(kBa, 6).setIdentity();
  G.block<3, 3>(kBg, 9).setIdentity();
  const double white_per_variance = noise_.per_sample ? 0.5 : 1.0 / dt;
  const double walk_per_variance = noise_.per_sample ? dt * dt : dt;
  Eigen::Matrix<double, 12, 1> q_diag;
  q_diag << Eigen::Vector3d::Constant(noise_.acc_n * noise_.acc_n * white_per_variance),
      Eigen::Vector3d::Constant(noise_.gyr_n * noise_.gyr_n * white_per_variance),
      Eigen::Vector3d::Constant(noise_.acc_w * noise_.acc_w * walk_per_variance),
      Eigen::Vector3d::Constant(noise_.gyr_w * noise_.gyr_w * walk_per_variance);

  covariance_ = F * covariance_ * F.transpose() + G * q_diag.asDiagonal() * G.transpose();
  covariance_ = 0.5 * (covariance_ + covariance_.transpose());
  jacobian_ = F * jacobian_;

  delta_p_ += delta_v_ * dt + 0.5 * acc * dt * dt;
  delta_v_ += acc * dt;
  delta_q_ = q1;
  sum_dt_ += dt;
}

Eigen::Vector3d ImuPreintegration::correctedDeltaP(const Eigen::Vector3d& ba,
                                                   const Eigen::Vector3d& bg) const {
  return delta_p_ + jacobian_.block<3, 3>(kP, kBa) * (ba - ba_) +
         jacobian_.block<3, 3>(kP, kBg) * (bg - bg_);
}

Eigen::Quaterniond ImuPreintegration::correctedDeltaQ(const Eigen::Vector3d& bg) const {
  return (delta_q_ * so3::exp(jacobian_.block<3, 3>(kQ, kBg) * (bg - bg_))).normalized();
}

Eigen::Vector3d ImuPreintegration::correctedDeltaV(const Eigen::Vector3d& ba,
                                                   const Eigen::Vector3d& bg) const {
  return delta_v_ + jacobian_.block<3, 3>(kV, kBa) * (ba - ba_) +
         jacobian_.block<3, 3>(kV, kBg) * (bg - bg_);
}

Eigen::Matrix<double, 15, 1> ImuPreintegration::residual(
    const Eigen::Vector3d& pi, const Eigen::Quaterniond& qi, const Eigen::Vector3d& vi,
    const Eigen::Vector3d& bai, const Eigen::Vector3d& bgi, const Eigen::Vector3d& pj,
    const Eigen::Quaterniond& qj, const Eigen::Vector3d& vj, const Eigen::Vector3d& baj,
    const Eigen::Vector3d& bgj, const Eigen::Vector3d& gravity) const {
  const double T = sum_dt_;
  const Eigen::Matrix3d Ri_T = qi.toRotationMatrix().transpose();
  Eigen::Matrix<double, 15, 1> r;
  r.segment<3>(kP) = Ri_T * (pj - pi - vi * T + 0.5 * gravity * T * T) - correctedDeltaP(bai, bgi);
  r.segment<3>(kQ) = so3::log(correctedDeltaQ(bgi).conjugate() * qi.conjugate() * qj);
  r.segment<3>(kV) = Ri_T * (vj - vi + gravity * T) - correctedDeltaV(bai, bgi);
  r.segment<3>(kBa) = baj - bai;
  r.segment<3>(kBg) = bgj - bgi;
  return r;
}

void ImuPreintegration::predict(const Eigen::Vector3d& pi, const Eigen::Quaterniond& qi,
                                const Eigen::Vector3d& vi, const Eigen::Vector3d& ba,
                                const Eigen::Vector3d& bg, const Eigen::Vector3d& gravity,
                                Eigen::Vector3d* pj, Eigen::Quaterniond* qj,
                                Eigen::Vector3d* vj) const {
  const double T = sum_dt_;
  *pj = pi + vi * T - 0.5 * gravity * T * T + qi * correctedDeltaP(ba, bg);
  *vj = vi - gravity * T + qi * correctedDeltaV(ba, bg);
  *qj = (qi * correctedDeltaQ(bg)).normalized();
}

}  // namespace e2vins
