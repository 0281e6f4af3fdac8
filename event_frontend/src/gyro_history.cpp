#include "e2vins/event_frontend/gyro_history.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace e2vins {
namespace {

Eigen::Matrix3d expSO3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

}  // namespace

GyroHistory::GyroHistory(double retention, double max_extrapolation)
    : retention_(retention), max_extrapolation_(max_extrapolation) {}

void GyroHistory::add(const ImuSample& sample) {
  if (!std::isfinite(sample.t) || !sample.gyr.allFinite() ||
      (!samples_.empty() && sample.t <= samples_.back().t)) {
    ++rejected_;
    return;
  }
  samples_.push_back(sample);
  while (samples_.size() > 2 && samples_.front().t < sample.t - retention_) samples_.pop_front();
}

Eigen::Vector3d GyroHistory::rateAt(double t, const Eigen::Vector3d& bias) const {
  if (samples_.empty()) return Eigen::Vector3d::Zero();
  if (t <= samples_.front().t) return samples_.front().gyr - bias;
  if (t >= samples_.back().t) return samples_.back().gyr - bias;
  const auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                                   [](double tt, const ImuSample& s) { return tt < s.t; });
  const ImuSample& b = *it;
  const ImuSample& a = *(it - 1);
  const double s = (t - a.t) / (b.t - a.t);
  return (1.0 - s) * a.gyr + s * b.gyr - bias;
}

bool GyroHistory::rotationsToEnd(double t_begin, double t_end, int bins,
                                 const Eigen::Vector3d& bias,
                                 std::vector<Eigen::Matrix3d>* rotations) const {
  rotations->clear();
  if (samples_.empty() || bins <= 0 || !(t_end > t_begin)) return false;
  if (t_begin < samples_.front().t - max_extrapolation_ ||
      t_end > samples_.back().t + max_extrapolation_)
    return false;

  // Orientation Q(t) relative to the first bin centre, stepped through the
  // bin centres and t_end; each step is split at IMU sample times so the
  // interpolated rate is linear inside a sub-step (its midpoint is exact).
  const double dt = (t_end - t_begin) / bins;
  std::vector<Eigen::Matrix3d> q(bins + 1);
  q[0].setIdentity();
  double t = t_begin + 0.5 * dt;
  auto next_sample = std::upper_bound(samples_.begin(), samples_.end(), t,
                                      [](double tt, const ImuSample& s) { return tt < s.t; });
  for (int i = 1; i <= bins; ++i) {
    const double target = (i < bins) ? t_begin + (i + 0.5) * dt : t_end;
    Eigen::Matrix3d r = q[i - 1];
    while (t < target) {
      double step_end = target;
      if (next_sample != samples_.end() && next_sample->t < target) step_end = next_sample->t;
      const Eigen::Vector3d w = rateAt(0.5 * (t + step_end), bias);
      r = r * expSO3(w * (step_end - t));
      t = step_end;
      if (next_sample != samples_.end() && next_sample->t <= t) ++next_sample;
    }
    q[i] = r;
  }
  const Eigen::Matrix3d end_inv = q[bins].transpose();
  rotations->resize(bins);
  for (int i = 0; i < bins; ++i) (*rotations)[i] = end_inv * q[i];
  return true;
}

bool GyroHistory::rotationBetween(double t_begin, double t_end, const Eigen::Vector3d& bias,
                                  Eigen::Matrix3d* rotation) const {
  // The first of fine bins (about 5 ms) gives R(t_end <- its centre); one
  // midpoint step over the half bin before it carries that back to t_begin.
  const int bins = std::max(1, static_cast<int>(std::ceil((t_end - t_begin) / 0.005)));
  std::vector<Eigen::Matrix3d> to_end;
  if (!rotationsToEnd(t_begin, t_end, bins, bias, &to_end)) return false;
  const double half_bin = 0.5 * (t_end - t_begin) / bins;
  const Eigen::Vector3d w = rateAt(t_begin + 0.5 * half_bin, bias);
  *rotation = to_end[0] * expSO3(w * half_bin).transpose();
  return true;
}

}  // namespace e2vins
