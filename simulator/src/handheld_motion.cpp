#include "e2vins/sim/handheld_motion.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>

namespace e2vins {
namespace sim {

double SineSeries::value(double t) const {
  double s = 0.0;
  for (const Term& k : terms) s += k.amp * std::sin(k.freq * t + k.phase);
  return s;
}

double SineSeries::rate(double t) const {
  double s = 0.0;
  for (const Term& k : terms) s += k.amp * k.freq * std::cos(k.freq * t + k.phase);
  return s;
}

double SineSeries::accel(double t) const {
  double s = 0.0;
  for (const Term& k : terms) s -= k.amp * k.freq * k.freq * std::sin(k.freq * t + k.phase);
  return s;
}

// Each stop holds the clock back by t - stop.tau(t): 0 before its window,
// wait + ramp after it. With disjoint windows the deficits simply add up.
double StopSchedule::tau(double t) const {
  double held = 0.0;
  for (const TimeWarp& w : stops) held += t - w.tau(t);
  return t - held;
}

double StopSchedule::rate(double t) const {
  double r = 1.0;
  for (const TimeWarp& w : stops) r -= 1.0 - w.rate(t);
  return r;
}

double StopSchedule::rateDot(double t) const {
  double d = 0.0;
  for (const TimeWarp& w : stops) d += w.rateDot(t);
  return d;
}

bool StopSchedule::stoppedAt(double t) const {
  for (const TimeWarp& w : stops) {
    if (w.active() && t >= w.t_stop && t <= w.resumeTime()) return true;
  }
  return false;
}

namespace {

// Quintic smoothstep on [0, 1] and its slope: slope and curvature vanish at
// both ends, so a turn starts and ends without a jump in the gyro's rate.
double smooth(double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }
double smoothRate(double u) { return 30.0 * u * u * (1.0 - u) * (1.0 - u); }

}  // namespace

// Phases of the turn: ease out [start, start + turn], hold, ease back.
double LookAround::value(double t) const {
  const double t1 = start + turn, t2 = t1 + hold, t3 = t2 + turn;
  if (t <= start || t >= t3) return 0.0;
  if (t < t1) return angle * smooth((t - start) / turn);
  if (t <= t2) return angle;
  return angle * (1.0 - smooth((t - t2) / turn));
}

double LookAround::rate(double t) const {
  const double t1 = start + turn, t2 = t1 + hold, t3 = t2 + turn;
  if (t <= start || t >= t3 || (t >= t1 && t <= t2)) return 0.0;
  if (t < t1) return angle / turn * smoothRate((t - start) / turn);
  return -angle / turn * smoothRate((t - t2) / turn);
}

WalkParams drawWalk(uint64_t seed, double duration) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0x5851F42D4C957F2Dull);
  auto uniform = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const double deg = M_PI / 180.0;
  WalkParams w;
  w.speed = uniform(0.5, 1.5);
  w.step_freq = uniform(1.5, 2.0);
  w.bob_amp = uniform(0.015, 0.035);
  w.sway_amp = uniform(0.01, 0.03);
  w.height = uniform(1.2, 1.6);
  w.pitch_offset = uniform(-3.0, 12.0) * deg;
  w.tremor_rms = uniform(0.02, 0.08) * deg;
  w.phase_seed = rng();

  // The start: at rest (up to tremor) for 1-3 s, then walking off.
  TimeWarp start;
  start.t_stop = 0.0;
  start.wait = uniform(1.0, 3.0);
  start.ramp = uniform(0.8, 1.5);
  w.stops.stops.push_back(start);
  for (double window_end = start.resumeTime() + start.ramp;;) {
    TimeWarp pause;
    pause.ramp = uniform(0.6, 1.2);
    pause.t_stop = window_end + uniform(8.0, 16.0) + pause.ramp;
    pause.wait = uniform(1.0, 4.0);
    if (pause.t_stop >= duration) break;
    w.stops.stops.push_back(pause);
    window_end = pause.resumeTime() + pause.ramp;
  }

  for (double t = start.resumeTime() + uniform(1.0, 3.0); t < duration;) {
    LookAround turn;
    turn.start = t;
    turn.angle = (uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0) * uniform(30.0, 100.0) * deg;
    turn.turn = 1.875 * std::abs(turn.angle) / (uniform(60.0, 120.0) * deg);
    turn.hold = uniform(0.3, 2.0);
    w.turns.push_back(turn);
    t = turn.end() + uniform(3.0, 9.0);
  }
  return w;
}

namespace {

// World <- frame rotation R = Rz(yaw) Ry(pitch) Rx(roll) and its angular
// rate in its own frame, from the Euler angles and their rates.
void eulerAttitude(double yaw, double pitch, double roll, double dyaw, double dpitch, double droll,
                   Eigen::Matrix3d* r, Eigen::Vector3d* omega) {
  *r = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
        Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
           .toRotationMatrix();
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  *omega = Eigen::Vector3d(droll - dyaw * sp, dpitch * cr + dyaw * sr * cp, -dpitch * sr + dyaw * cr * cp);
}

}  // namespace

HandheldMotion::HandheldMotion(const WalkParams& params) : params_(params) {
  std::mt19937_64 rng(params.phase_seed);
  auto uniform = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto term = [&](double amp, double freq) { return SineSeries::Term{amp, freq, uniform(0.0, 2.0 * M_PI)}; };
  const double step = 2.0 * M_PI * params.step_freq, stride = 0.5 * step;
  const double b = params.bob_amp;
  // One vertical bob and one forward surge per step, one lateral sway (and
  // the hand's yaw and roll with it) per stride of two steps.
  bob_.terms = {term(b, step), term(0.25 * b, 2.0 * step)};
  surge_.terms = {term(0.4 * b, step)};
  sway_.terms = {term(params.sway_amp, stride)};
  wander_y_.terms = {term(0.4, 2.0 * M_PI / 18.0), term(0.15, 2.0 * M_PI / 7.0)};
  yaw_.terms = {term(0.08, 2.0 * M_PI / 15.0), term(0.04, 2.0 * M_PI / 6.5), term(0.025, stride)};
  pitch_.terms = {term(0.03, 2.0 * M_PI / 9.0), term(0.012, step)};
  roll_.terms = {term(0.03, stride), term(0.02, 2.0 * M_PI / 11.0)};
  // Tremor: three 4-10 Hz tones per axis (RMS tremor_rms) and a slow drift of the hand.
  const double a = params.tremor_rms / std::sqrt(1.5);
  for (SineSeries* axis : {&tremor_yaw_, &tremor_pitch_, &tremor_roll_}) {
    for (int k = 0; k < 3; ++k) axis->terms.push_back(term(a, 2.0 * M_PI * uniform(4.0, 10.0)));
    axis->terms.push_back(term(3.0 * a, 2.0 * M_PI * uniform(0.3, 1.2)));
  }
}

BodyState HandheldMotion::at(double t) const {
  const StopSchedule& clock = params_.stops;
  const double u = clock.tau(t), r = clock.rate(t), r_dot = clock.rateDot(t);
  const Eigen::Vector3d p(params_.speed * u + surge_.value(u), wander_y_.value(u) + sway_.value(u),
                          params_.height + bob_.value(u));
  const Eigen::Vector3d dp(params_.speed + surge_.rate(u), wander_y_.rate(u) + sway_.rate(u), bob_.rate(u));
  const Eigen::Vector3d ddp(surge_.accel(u), wander_y_.accel(u) + sway_.accel(u), bob_.accel(u));

  // The walking clock runs at rate r (its Euler rates scale by r); the
  // look-arounds run on the true clock: one may look around standing still.
  double yaw = yaw_.value(u), dyaw = r * yaw_.rate(u);
  for (const LookAround& turn : params_.turns) {
    yaw += turn.value(t);
    dyaw += turn.rate(t);
  }
  Eigen::Matrix3d r_walk, r_tremor;
  Eigen::Vector3d w_walk, w_tremor;
  eulerAttitude(yaw, params_.pitch_offset + pitch_.value(u), roll_.value(u), dyaw, r * pitch_.rate(u),
                r * roll_.rate(u), &r_walk, &w_walk);
  eulerAttitude(tremor_yaw_.value(t), tremor_pitch_.value(t), tremor_roll_.value(t), tremor_yaw_.rate(t),
                tremor_pitch_.rate(t), tremor_roll_.rate(t), &r_tremor, &w_tremor);

  BodyState s;
  s.t = t;
  s.p = p;
  s.v = dp * r;
  s.a = ddp * (r * r) + dp * r_dot;
  // R = R_walk R_tremor  =>  omega = R_tremor^T omega_walk + omega_tremor.
  s.q = Eigen::Quaterniond(r_walk * r_tremor).normalized();
  s.omega = r_tremor.transpose() * w_walk + w_tremor;
  return s;
}

}  // namespace sim
}  // namespace e2vins
