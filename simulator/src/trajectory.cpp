#include "e2vins/sim/trajectory.h"

#include "e2vins/sim/handheld_motion.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace e2vins {
namespace sim {

double SineSum::value(double t) const {
  double s = 0.0;
  for (size_t k = 0; k < amp.size(); ++k) s += amp[k] * std::sin(freq[k] * t + phase[k]);
  return s;
}

double SineSum::rate(double t) const {
  double s = 0.0;
  for (size_t k = 0; k < amp.size(); ++k) s += amp[k] * freq[k] * std::cos(freq[k] * t + phase[k]);
  return s;
}

double SineSum::accel(double t) const {
  double s = 0.0;
  for (size_t k = 0; k < amp.size(); ++k) {
    s -= amp[k] * freq[k] * freq[k] * std::sin(freq[k] * t + phase[k]);
  }
  return s;
}

namespace {

SineSum makeSines(double a0, double w0, double a1, double w1, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
  SineSum s;
  s.amp = {a0, a1};
  s.freq = {w0, w1};
  s.phase = {phase(*rng), phase(*rng)};
  return s;
}

}  // namespace

// Phases: cruise until t1 = t_stop - ramp, brake until t_stop, stand until
// t3 = t_stop + wait, speed up until t3 + ramp, cruise.
double TimeWarp::tau(double t) const {
  if (!active()) return t;
  const double t1 = t_stop - ramp, t3 = t_stop + wait;
  if (t <= t1) return t;
  if (t <= t_stop) {
    const double u = (t - t1) / ramp;
    return t1 + 0.5 * ramp * (u + std::sin(M_PI * u) / M_PI);
  }
  if (t <= t3) return t1 + 0.5 * ramp;
  if (t <= t3 + ramp) {
    const double u = (t - t3) / ramp;
    return t1 + 0.5 * ramp + 0.5 * ramp * (u - std::sin(M_PI * u) / M_PI);
  }
  return t1 + ramp + (t - t3 - ramp);
}

double TimeWarp::rate(double t) const {
  if (!active()) return 1.0;
  const double t1 = t_stop - ramp, t3 = t_stop + wait;
  if (t <= t1 || t >= t3 + ramp) return 1.0;
  if (t <= t_stop) return 0.5 * (1.0 + std::cos(M_PI * (t - t1) / ramp));
  if (t <= t3) return 0.0;
  return 0.5 * (1.0 - std::cos(M_PI * (t - t3) / ramp));
}

double TimeWarp::rateDot(double t) const {
  if (!active()) return 0.0;
  const double t1 = t_stop - ramp, t3 = t_stop + wait;
  if (t <= t1 || t >= t3 + ramp || (t >= t_stop && t <= t3)) return 0.0;
  if (t < t_stop) return -0.5 * M_PI / ramp * std::sin(M_PI * (t - t1) / ramp);
  return 0.5 * M_PI / ramp * std::sin(M_PI * (t - t3) / ramp);
}

int WarpedClock::current(double t) const {
  int k = -1;
  while (k + 1 < static_cast<int>(stops.size()) && stops[k + 1].windowStart() <= t) ++k;
  return k;
}

double WarpedClock::tau(double t) const {
  const int k = current(t);
  if (k < 0) return t;
  double held = 0.0;  // by the stops before k, each over by now
  for (int j = 0; j < k; ++j) held += stops[j].wait + stops[j].ramp;
  return stops[k].tau(t) - held;
}

double WarpedClock::rate(double t) const {
  const int k = current(t);
  return k < 0 ? 1.0 : stops[k].rate(t);
}

double WarpedClock::rateDot(double t) const {
  const int k = current(t);
  return k < 0 ? 0.0 : stops[k].rateDot(t);
}

bool WarpedClock::stoppedAt(double t) const {
  const int k = current(t);
  return k >= 0 && t >= stops[k].t_stop && t <= stops[k].resumeTime();
}

namespace {

// The active stops, checked for the order and disjoint windows WarpedClock needs.
std::vector<TimeWarp> checkedStops(const std::vector<TimeWarp>& stops) {
  std::vector<TimeWarp> active;
  for (const TimeWarp& w : stops) {
    if (!w.active()) continue;
    if (!(w.ramp > 0.0)) throw std::invalid_argument("a standstill needs a ramp > 0");
    if (!active.empty() && w.windowStart() < active.back().windowEnd()) {
      throw std::invalid_argument("standstill at " + std::to_string(w.t_stop) +
                                  " s overlaps the one before (or is out of order)");
    }
    active.push_back(w);
  }
  return active;
}

}  // namespace

Trajectory::Trajectory(MotionKind kind, const Eigen::Matrix3d& body_nominal, uint64_t seed,
                       const std::vector<TimeWarp>& stops)
    : kind_(kind), body_nominal_(body_nominal), clock_{checkedStops(stops)} {
  std::mt19937_64 rng(seed * 7919 + 17);
  if (kind == MotionKind::kStreet) {
    // Forward drive at ~4.5 m/s with sway: accelerations of 0.5-2 m/s^2 on
    // every axis and angular rates of 0.2-0.4 rad/s, enough for mono VIO
    // to see scale and gravity within the first seconds.
    mean_speed_ = 4.5;
    x_ = makeSines(0.6, 1.1, 0.15, 2.3, &rng);
    y_ = makeSines(0.45, 1.5, 0.2, 2.7, &rng);
    z_ = makeSines(0.12, 2.2, 0.05, 3.7, &rng);
    yaw_ = makeSines(0.12, 1.3, 0.05, 2.9, &rng);
    pitch_ = makeSines(0.05, 2.1, 0.03, 3.3, &rng);
    roll_ = makeSines(0.06, 1.7, 0.03, 3.1, &rng);
  } else {
    // Rotation in place: larger angles, no translation at all.
    yaw_ = makeSines(0.35, 1.1, 0.1, 2.3, &rng);
    pitch_ = makeSines(0.15, 1.7, 0.05, 2.9, &rng);
    roll_ = makeSines(0.1, 1.3, 0.04, 3.1, &rng);
  }
}

Trajectory::Trajectory(const WalkParams& walk, const Eigen::Matrix3d& body_nominal)
    : kind_(MotionKind::kHandheld),
      body_nominal_(body_nominal),
      mean_speed_(walk.speed),
      handheld_(std::make_shared<HandheldMotion>(walk)) {}

BodyState Trajectory::at(double t) const {
  if (handheld_) {
    // The walk moves a forward-left-up frame; the layout's body sits on it as R_wb = R_walk R_nominal.
    BodyState s = handheld_->at(t);
    s.q = Eigen::Quaterniond(s.q.toRotationMatrix() * body_nominal_).normalized();
    s.omega = body_nominal_.transpose() * s.omega;
    return s;
  }
  if (clock_.stops.empty()) return unwarped(t);
  BodyState s = unwarped(clock_.tau(t));
  const double r = clock_.rate(t), r_dot = clock_.rateDot(t);
  s.t = t;
  s.a = s.a * (r * r) + s.v * r_dot;
  s.v *= r;
  s.omega *= r;
  return s;
}

BodyState Trajectory::unwarped(double t) const {
  BodyState s;
  s.t = t;
  s.p = Eigen::Vector3d(mean_speed_ * t + x_.value(t), y_.value(t), height_ + z_.value(t));
  s.v = Eigen::Vector3d(mean_speed_ + x_.rate(t), y_.rate(t), z_.rate(t));
  s.a = Eigen::Vector3d(x_.accel(t), y_.accel(t), z_.accel(t));

  const double psi = yaw_.value(t), theta = pitch_.value(t), phi = roll_.value(t);
  const double dpsi = yaw_.rate(t), dtheta = pitch_.rate(t), dphi = roll_.rate(t);
  const Eigen::Matrix3d r_euler = (Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
  // Angular rate of R = Rz(psi) Ry(theta) Rx(phi) expressed in its own frame.
  const double sphi = std::sin(phi), cphi = std::cos(phi);
  const double sth = std::sin(theta), cth = std::cos(theta);
  const Eigen::Vector3d omega_euler(dphi - dpsi * sth, dtheta * cphi + dpsi * sphi * cth,
                                    -dtheta * sphi + dpsi * cphi * cth);
  // R_wb = R_euler * R_nominal  =>  omega_b = R_nominal^T omega_euler.
  s.q = Eigen::Quaterniond(r_euler * body_nominal_).normalized();
  s.omega = body_nominal_.transpose() * omega_euler;
  return s;
}

}  // namespace sim
}  // namespace e2vins
