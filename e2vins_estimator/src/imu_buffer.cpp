#include "e2vins/estimator/imu_buffer.h"

#include <cmath>

namespace e2vins {
namespace {

ImuSample lerp(const ImuSample& a, const ImuSample& b, double t) {
  ImuSample s;
  s.t = t;
  const double span = b.t - a.t;
  const double u = span > 0 ? (t - a.t) / span : 0.0;
  s.acc = (1 - u) * a.acc + u * b.acc;
  s.gyr = (1 - u) * a.gyr + u * b.gyr;
  return s;
}

}  // namespace

bool ImuBuffer::add(const ImuSample& s) {
  if (!std::isfinite(s.t) || !s.acc.allFinite() || !s.gyr.allFinite() || s.t <= last_t_) {
    ++dropped_;
    return false;
  }
  last_t_ = s.t;
  samples_.push_back(s);
  return true;
}

void ImuBuffer::startAt(double t) {
  cut_ = interpolate(t);
  have_cut_ = true;
  while (!samples_.empty() && samples_.front().t <= t) samples_.pop_front();
}

bool ImuBuffer::cutAt(double t, const Eigen::Vector3d& ba, const Eigen::Vector3d& bg, const ImuNoise& noise,
                      std::shared_ptr<ImuPreintegration>* interval) {
  const ImuSample end = interpolate(t);
  *interval = std::make_shared<ImuPreintegration>(cut_, ba, bg, noise);
  int inside = 0;
  for (const ImuSample& s : samples_) {
    if (s.t <= cut_.t) continue;
    if (s.t >= t) break;
    (*interval)->push(s);
    ++inside;
  }
  (*interval)->push(end);
  while (!samples_.empty() && samples_.front().t <= t) samples_.pop_front();
  cut_ = end;
  return inside > 0 || (*interval)->sumDt() > 0;
}

void ImuBuffer::clear() {
  samples_.clear();
  cut_ = ImuSample();
  last_t_ = -1e300;
}

ImuSample ImuBuffer::interpolate(double t) const {
  bool have_prev = have_cut_;
  ImuSample prev = cut_;
  for (const ImuSample& s : samples_) {
    if (s.t <= t) {
      prev = s;
      have_prev = true;
    } else {
      if (!have_prev) {
        ImuSample first = s;
        first.t = t;
        return first;
      }
      return lerp(prev, s, t);
    }
  }
  prev.t = t;  // no sample after t: hold the last one
  return prev;
}

}  // namespace e2vins
