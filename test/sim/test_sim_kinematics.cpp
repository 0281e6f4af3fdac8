// Trajectory derivatives, IMU synthesis and speed profiles: numerical checks.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include "e2vins/sim/handheld_motion.h"
#include "e2vins/sim/imu_synth.h"
#include "e2vins/sim/layout.h"
#include "e2vins/sim/options.h"
#include "e2vins/sim/scenario.h"
#include "e2vins/sim/scene.h"
#include "e2vins/sim/sensor_timing.h"
#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace sim {
namespace {

Eigen::Quaterniond expQ(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, w / a));
}

class KinematicsTest : public ::testing::TestWithParam<LayoutKind> {};

TEST_P(KinematicsTest, AnalyticDerivativesMatchFiniteDifferences) {
  const Layout layout = makeLayout(GetParam());
  const Trajectory traj(MotionKind::kStreet, layout.body_nominal, 5);
  const double h = 1e-5;
  for (double t : {0.0, 1.3, 7.7, 22.1}) {
    const BodyState s = traj.at(t), sp = traj.at(t + h), sm = traj.at(t - h);
    EXPECT_LT(((sp.p - sm.p) / (2 * h) - s.v).norm(), 1e-6);
    EXPECT_LT(((sp.v - sm.v) / (2 * h) - s.a).norm(), 1e-6);
    // omega_b = log(q(t)^-1 q(t+h)) / h (body frame)
    const Eigen::AngleAxisd d(s.q.conjugate() * sp.q);
    const Eigen::AngleAxisd d0(sm.q.conjugate() * s.q);
    const Eigen::Vector3d w = 0.5 * (d.angle() * d.axis() + d0.angle() * d0.axis()) / h;
    EXPECT_LT((w - s.omega).norm(), 1e-5) << "t = " << t;
  }
}

TEST_P(KinematicsTest, ExcitationIsEnoughForInitialization) {
  const Layout layout = makeLayout(GetParam());
  const Trajectory traj(MotionKind::kStreet, layout.body_nominal, 1);
  Eigen::Vector3d max_acc = Eigen::Vector3d::Zero();
  double max_rate = 0.0;
  for (double t = 0.0; t < 5.0; t += 0.01) {
    const BodyState s = traj.at(t);
    max_acc = max_acc.cwiseMax(s.a.cwiseAbs());
    max_rate = std::max(max_rate, s.omega.norm());
    EXPECT_GT(s.v.x(), 3.0);  // always moving forward
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(max_acc[k], 0.5);
    EXPECT_LT(max_acc[k], 2.5);
  }
  EXPECT_GT(max_rate, 0.2);
  EXPECT_LT(max_rate, 0.8);
}

// Midpoint integration of a noise-free IMU sampled at `times` (any
// spacing), started at the true state at times[0]: where the trajectory's
// own derivatives would take it.
BodyState integrateNoiseFreeImuAt(const Trajectory& traj, const std::vector<double>& times) {
  ImuNoise noise;
  ImuSynthesizer imu(noise, 3, /*noise_free=*/true);
  const Eigen::Vector3d g(0, 0, -noise.g_norm);
  BodyState s = traj.at(times.front());
  ImuSample prev = imu.measure(s);
  for (size_t k = 1; k < times.size(); ++k) {
    const double dt = times[k] - times[k - 1];
    const ImuSample cur = imu.measure(traj.at(times[k]));
    const Eigen::Quaterniond q_next = (s.q * expQ(0.5 * (prev.gyr + cur.gyr) * dt)).normalized();
    const Eigen::Vector3d a = 0.5 * (s.q * prev.acc + q_next * cur.acc) + g;
    s.p += s.v * dt + 0.5 * a * dt * dt;
    s.v += a * dt;
    s.q = q_next;
    prev = cur;
  }
  s.t = times.back();
  return s;
}

// The same at the nominal 200 Hz over `seconds` from t0.
BodyState integrateNoiseFreeImu(const Trajectory& traj, double t0, double seconds) {
  const double dt = 1.0 / ImuNoise().rate;
  const int steps = static_cast<int>(std::lround(seconds / dt));
  std::vector<double> times;
  for (int k = 0; k <= steps; ++k) times.push_back(t0 + k * dt);
  return integrateNoiseFreeImuAt(traj, times);
}

TEST_P(KinematicsTest, NoiseFreeImuIntegratesToGroundTruthWithin2cm) {
  const Layout layout = makeLayout(GetParam());
  const Trajectory traj(MotionKind::kStreet, layout.body_nominal, 3);
  const double t0 = 2.0;
  const BodyState start = traj.at(t0);
  const BodyState integrated = integrateNoiseFreeImu(traj, t0, 5.0);
  const Eigen::Vector3d p = integrated.p, v = integrated.v;
  const Eigen::Quaterniond q = integrated.q;
  const BodyState end = traj.at(integrated.t);
  std::printf("%s: position error after 5 s of noise-free IMU: %.2e m\n", toString(GetParam()), (p - end.p).norm());
  EXPECT_LT((p - end.p).norm(), 0.02);
  EXPECT_LT((v - end.v).norm(), 0.01);
  EXPECT_LT(Eigen::AngleAxisd(q.conjugate() * end.q).angle(), 1e-3);
  EXPECT_GT((end.p - start.p).norm(), 15.0);  // it did travel
}

// The junction's standstill is a time warp: derivatives stay exact through
// the brake, the wait and the start, and the body is at rest while it waits.
TEST_P(KinematicsTest, StandstillKeepsDerivativesExactAndTheBodyAtRest) {
  const Layout layout = makeLayout(GetParam());
  TimeWarp warp;
  warp.t_stop = 4.0;
  warp.wait = 6.0;
  warp.ramp = 2.0;
  const Trajectory traj(MotionKind::kStreet, layout.body_nominal, 5, {warp});
  const double h = 1e-5;
  for (double t : {1.0, 2.0, 2.7, 3.5, 3.99, 4.0, 6.0, 9.99, 10.0, 10.01, 11.0, 11.9, 12.0, 14.0}) {
    const BodyState s = traj.at(t), sp = traj.at(t + h), sm = traj.at(t - h);
    EXPECT_LT(((sp.p - sm.p) / (2 * h) - s.v).norm(), 1e-6) << "t = " << t;
    EXPECT_LT(((sp.v - sm.v) / (2 * h) - s.a).norm(), 1e-4) << "t = " << t;
    const Eigen::AngleAxisd d(s.q.conjugate() * sp.q);
    const Eigen::AngleAxisd d0(sm.q.conjugate() * s.q);
    const Eigen::Vector3d w = 0.5 * (d.angle() * d.axis() + d0.angle() * d0.axis()) / h;
    EXPECT_LT((w - s.omega).norm(), 1e-5) << "t = " << t;
  }
  for (double t = 4.0; t <= 10.0; t += 0.25) {
    const BodyState s = traj.at(t);
    EXPECT_EQ(s.v.norm(), 0.0) << "t = " << t;
    EXPECT_EQ(s.a.norm(), 0.0) << "t = " << t;
    EXPECT_EQ(s.omega.norm(), 0.0) << "t = " << t;
    EXPECT_LT((s.p - traj.at(4.0).p).norm(), 1e-12);
  }
  // Before the brake and after the start it is the base trajectory, shifted in time.
  const Trajectory base(MotionKind::kStreet, layout.body_nominal, 5);
  EXPECT_LT((traj.at(1.5).p - base.at(1.5).p).norm(), 1e-12);
  EXPECT_LT((traj.at(15.0).p - base.at(15.0 - 6.0 - 2.0).p).norm(), 1e-9);
  // Braking stays a car's: a few m/s^2 at most.
  double max_acc = 0.0;
  for (double t = 1.5; t < 12.5; t += 0.01) max_acc = std::max(max_acc, traj.at(t).a.norm());
  EXPECT_LT(max_acc, 6.0);
}

// A noise-free IMU integrated through the whole stop lands on the truth.
TEST_P(KinematicsTest, NoiseFreeImuIntegratesThroughTheStandstill) {
  const Layout layout = makeLayout(GetParam());
  const std::vector<TimeWarp> stops = scenarioStops(Scenario::kJunctionStop, 1003, 40.0);
  ASSERT_EQ(stops.size(), 1u);
  const TimeWarp& warp = stops.front();
  const Trajectory traj(MotionKind::kStreet, layout.body_nominal, 1003, stops);
  const BodyState integrated =
      integrateNoiseFreeImu(traj, warp.t_stop - warp.ramp - 0.5, warp.wait + 2 * warp.ramp + 1.0);
  const Eigen::Vector3d p = integrated.p, v = integrated.v;
  const Eigen::Quaterniond q = integrated.q;
  const BodyState end = traj.at(integrated.t);
  EXPECT_LT((p - end.p).norm(), 0.02);
  EXPECT_LT((v - end.v).norm(), 0.01);
  EXPECT_LT(Eigen::AngleAxisd(q.conjugate() * end.q).angle(), 1e-3);
}

// The handheld walk: exact derivatives everywhere, through the standstills
// (the warped walking clock) and the look-arounds (true clock).
TEST_P(KinematicsTest, HandheldDerivativesMatchFiniteDifferences) {
  const Layout layout = makeLayout(GetParam());
  for (uint64_t seed : {1, 2, 3}) {
    const WalkParams walk = drawWalk(seed, 40.0);
    const Trajectory traj(walk, layout.body_nominal);
    std::vector<double> times = {0.3, 5.0, 11.1, 17.7, 29.3};
    for (const TimeWarp& w : walk.stops.stops) {
      for (double t : {w.t_stop - 0.5 * w.ramp, w.t_stop + 0.5 * w.wait, w.resumeTime() + 0.3 * w.ramp}) {
        if (t > 0.01) times.push_back(t);
      }
    }
    for (const LookAround& l : walk.turns) {
      for (double t : {l.start + 0.3 * l.turn, l.start + 0.5 * l.turn, l.end() - 0.4 * l.turn}) times.push_back(t);
    }
    const double h = 1e-5;
    for (double t : times) {
      const BodyState s = traj.at(t), sp = traj.at(t + h), sm = traj.at(t - h);
      EXPECT_LT(((sp.p - sm.p) / (2 * h) - s.v).norm(), 1e-6) << "seed " << seed << " t = " << t;
      EXPECT_LT(((sp.v - sm.v) / (2 * h) - s.a).norm(), 1e-5) << "seed " << seed << " t = " << t;
      const Eigen::AngleAxisd d(s.q.conjugate() * sp.q);
      const Eigen::AngleAxisd d0(sm.q.conjugate() * s.q);
      const Eigen::Vector3d w = 0.5 * (d.angle() * d.axis() + d0.angle() * d0.axis()) / h;
      EXPECT_LT((w - s.omega).norm(), 1e-5) << "seed " << seed << " t = " << t;
    }
  }
}

// A noise-free IMU integrated over 25 s of walking (the start standstill's
// end, look-arounds, a pause) lands on the truth, sampled regularly at 200 Hz
// or at the handheld clock's irregular instants, and converges to it.
TEST_P(KinematicsTest, NoiseFreeImuIntegratesToGroundTruthOnTheHandheldWalk) {
  const Layout layout = makeLayout(GetParam());
  const uint64_t seed = 2;
  const WalkParams walk = drawWalk(seed, 40.0);
  ASSERT_GE(walk.stops.stops.size(), 2u);
  ASSERT_LT(walk.stops.stops[1].resumeTime(), 25.0);  // a pause within the window
  ASSERT_FALSE(walk.turns.empty());
  const Trajectory traj(walk, layout.body_nominal);
  std::vector<double> irregular;
  for (double t : imuTimes(drawSensorClock(seed), 200.0, 25.5)) {
    if (t >= 0.5) irregular.push_back(t);
  }
  double max_rate = 0.0;
  for (double t = 0.5; t < 25.5; t += 0.01) max_rate = std::max(max_rate, traj.at(t).omega.norm());
  EXPECT_GT(max_rate, 1.0);  // it did look around
  for (const bool regular : {true, false}) {
    const BodyState integrated =
        regular ? integrateNoiseFreeImu(traj, 0.5, 25.0) : integrateNoiseFreeImuAt(traj, irregular);
    const BodyState end = traj.at(integrated.t);
    std::printf("%s handheld, %s IMU: after %.1f s, position error %.2e m, velocity %.2e m/s, attitude %.2e rad\n",
                toString(GetParam()), regular ? "regular" : "irregular", integrated.t - 0.5,
                (integrated.p - end.p).norm(), (integrated.v - end.v).norm(),
                Eigen::AngleAxisd(integrated.q.conjugate() * end.q).angle());
    EXPECT_LT((integrated.p - end.p).norm(), 0.03);
    EXPECT_LT((integrated.v - end.v).norm(), 0.005);
    EXPECT_LT(Eigen::AngleAxisd(integrated.q.conjugate() * end.q).angle(), 1e-3);
    EXPECT_GT((end.p - traj.at(0.5).p).norm(), 5.0);  // it did walk
  }
  // What is left is the integrator's own O(dt^2) error, not a mismatch
  // between the IMU and the path: at 8x the rate it is 64x smaller.
  std::vector<double> fine;
  for (int k = 0; k <= 25 * 1600; ++k) fine.push_back(0.5 + k / 1600.0);
  const BodyState integrated = integrateNoiseFreeImuAt(traj, fine);
  EXPECT_LT((integrated.p - traj.at(integrated.t).p).norm(), 5e-4);
}

INSTANTIATE_TEST_SUITE_P(Layouts, KinematicsTest, ::testing::Values(LayoutKind::kEcmd, LayoutKind::kViode));

TEST(HandheldWalk, DrawsAreInTheirRanges) {
  const double deg = M_PI / 180.0;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const WalkParams w = drawWalk(seed, 60.0);
    EXPECT_GE(w.speed, 0.5);
    EXPECT_LE(w.speed, 1.5);
    EXPECT_GE(w.step_freq, 1.5);
    EXPECT_LE(w.step_freq, 2.0);
    ASSERT_GE(w.stops.stops.size(), 2u) << "a 60 s walk has a pause";
    const TimeWarp& start = w.stops.stops.front();
    EXPECT_EQ(start.t_stop, 0.0);
    EXPECT_GE(start.wait, 1.0);
    EXPECT_LE(start.wait, 3.0);
    for (size_t k = 1; k < w.stops.stops.size(); ++k) {
      const TimeWarp &a = w.stops.stops[k - 1], &b = w.stops.stops[k];
      EXPECT_GT(b.t_stop - b.ramp, a.resumeTime() + a.ramp) << "overlapping stops, seed " << seed;
      EXPECT_GE(b.wait, 1.0);
      EXPECT_LE(b.wait, 4.0);
    }
    ASSERT_FALSE(w.turns.empty());
    EXPECT_GT(w.turns.front().start, start.resumeTime());
    for (size_t k = 0; k < w.turns.size(); ++k) {
      const LookAround& l = w.turns[k];
      EXPECT_GE(std::abs(l.angle), 30.0 * deg - 1e-12);
      EXPECT_LE(std::abs(l.angle), 100.0 * deg + 1e-12);
      EXPECT_GE(l.peakRate(), 60.0 * deg - 1e-9);
      EXPECT_LE(l.peakRate(), 120.0 * deg + 1e-9);
      if (k) {
        EXPECT_GT(l.start, w.turns[k - 1].end());
      }
    }
  }
}

// What a walking hand does: still (up to tremor) at the start, then steps
// at the drawn frequency with a few cm of bob, look-arounds near their
// drawn peak rate, and accelerations and rates without jumps (C2).
TEST(HandheldWalk, MovesLikeAWalkingHand) {
  const uint64_t seed = 4;
  const WalkParams walk = drawWalk(seed, 60.0);
  const Trajectory traj(walk, Eigen::Matrix3d::Identity());
  const TimeWarp& start = walk.stops.stops.front();
  const Eigen::Vector3d p0 = traj.at(0.0).p;
  double tremor = 0.0;
  int still = 0;
  for (double t = 0.0; t <= start.wait; t += 0.01, ++still) {
    const BodyState s = traj.at(t);
    EXPECT_EQ(s.v.norm(), 0.0) << "t = " << t;
    EXPECT_EQ(s.a.norm(), 0.0) << "t = " << t;
    EXPECT_LT((s.p - p0).norm(), 1e-12) << "t = " << t;
    tremor += s.omega.squaredNorm();
  }
  tremor = std::sqrt(tremor / still);
  EXPECT_GT(tremor, 0.003);  // the hand trembles (rad/s RMS)...
  EXPECT_LT(tremor, 0.08);   // ...but does not turn

  // A walking stretch between the start and the first pause.
  const double t0 = start.resumeTime() + start.ramp, t1 = walk.stops.stops[1].t_stop - walk.stops.stops[1].ramp;
  ASSERT_GT(t1 - t0, 7.0);
  const double mean_vx = (traj.at(t1).p.x() - traj.at(t0).p.x()) / (t1 - t0);
  EXPECT_NEAR(mean_vx, walk.speed, 0.03 * walk.speed);
  double z_lo = 1e9, z_hi = -1e9, best_power = 0.0, best_hz = 0.0;
  double z_sum = 0.0;
  int z_count = 0;
  for (double t = t0; t < t1; t += 0.005, ++z_count) {
    z_lo = std::min(z_lo, traj.at(t).p.z());
    z_hi = std::max(z_hi, traj.at(t).p.z());
    z_sum += traj.at(t).p.z();
  }
  const double z_mean = z_sum / z_count;
  for (double hz = 0.5; hz <= 4.0; hz += 0.01) {  // the strongest tone of the vertical motion
    std::complex<double> sum = 0.0;
    for (double t = t0; t < t1; t += 0.01) sum += (traj.at(t).p.z() - z_mean) * std::polar(1.0, -2.0 * M_PI * hz * t);
    if (std::abs(sum) > best_power) {
      best_power = std::abs(sum);
      best_hz = hz;
    }
  }
  std::printf("seed %llu: %.2f m/s, bob %.1f cm peak to peak, strongest vertical tone %.2f Hz (steps %.2f Hz)\n",
              static_cast<unsigned long long>(seed), mean_vx, 100.0 * (z_hi - z_lo), best_hz, walk.step_freq);
  EXPECT_GT(z_hi - z_lo, 0.02);
  EXPECT_LT(z_hi - z_lo, 0.10);
  EXPECT_NEAR(best_hz, walk.step_freq, 0.1);

  double max_yaw_rate = 0.0, max_da = 0.0, max_dw = 0.0;
  const double h = 1e-4;
  for (double t = 0.0; t < 60.0; t += 0.002) {
    const BodyState s = traj.at(t), n = traj.at(t + h);
    max_yaw_rate = std::max(max_yaw_rate, std::abs((s.q * s.omega).z()));
    max_da = std::max(max_da, (n.a - s.a).norm());
    max_dw = std::max(max_dw, (n.omega - s.omega).norm());
  }
  double drawn_peak = 0.0;
  for (const LookAround& l : walk.turns) drawn_peak = std::max(drawn_peak, l.peakRate());
  std::printf("seed %llu: yaw rate up to %.0f deg/s (drawn %.0f); largest change over 0.1 ms: %.2e m/s^2, %.2e rad/s\n",
              static_cast<unsigned long long>(seed), max_yaw_rate * 180.0 / M_PI, drawn_peak * 180.0 / M_PI, max_da,
              max_dw);
  EXPECT_NEAR(max_yaw_rate, drawn_peak, 0.25);
  EXPECT_LT(max_da, 0.01);  // no jump in the specific force...
  EXPECT_LT(max_dw, 0.01);  // ...nor in the angular rate
}


TEST(ImuSynth, WhiteNoiseAndBiasWalkMatchTheFigures) {
  const Trajectory traj(MotionKind::kRotation, Eigen::Matrix3d::Identity(), 1);
  ImuNoise noise;
  noise.acc_bias0_sigma = 0.0;
  noise.gyr_bias0_sigma = 0.0;
  noise.acc_w = 0.0;
  noise.gyr_w = 0.0;
  ImuSynthesizer imu(noise, 11, false);
  const double dt = 1.0 / noise.rate;
  double sa = 0, sg = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const BodyState s = traj.at(k * dt);
    const ImuSample m = imu.measure(s);
    sa += (m.acc - ImuSynthesizer::specificForce(s, noise.g_norm)).squaredNorm();
    sg += (m.gyr - s.omega).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sa / (3 * n)), noise.acc_n / std::sqrt(dt), 0.02 * noise.acc_n / std::sqrt(dt));
  EXPECT_NEAR(std::sqrt(sg / (3 * n)), noise.gyr_n / std::sqrt(dt), 0.02 * noise.gyr_n / std::sqrt(dt));

  ImuNoise walk;
  walk.acc_bias0_sigma = walk.gyr_bias0_sigma = 0.0;
  double spread = 0.0;
  const int runs = 200, steps = 2000;  // 10 s each
  for (int r = 0; r < runs; ++r) {
    ImuSynthesizer w(walk, 100 + r, false);
    for (int k = 0; k < steps; ++k) w.measure(traj.at(k * dt));
    spread += w.gyrBias().squaredNorm();
  }
  const double expected = walk.gyr_w * std::sqrt(steps * dt);  // per axis after 10 s
  EXPECT_NEAR(std::sqrt(spread / (3 * runs)), expected, 0.12 * expected);
}

TEST(ImuSynth, AtRestMeasuresGravityUp) {
  BodyState s;  // identity attitude, no motion
  EXPECT_LT((ImuSynthesizer::specificForce(s, 9.81) - Eigen::Vector3d(0, 0, 9.81)).norm(), 1e-12);
}

TEST(SpeedProfile, DistanceIsTheExactIntegralAndStopsAreStops) {
  const SpeedProfile p({{2.0, 8.0}, {3.0, 0.0}, {5.0, 0.0}, {6.5, 8.0}});
  double numeric = 0.0;
  const double h = 1e-4;
  for (int k = 0; k < 90000; ++k) numeric += h * p.speed((k + 0.5) * h);
  EXPECT_NEAR(p.distance(9.0), numeric, 1e-6);
  EXPECT_NEAR(p.distance(9.0), 16 + 4 + 0 + 6 + 20, 1e-9);
  EXPECT_EQ(p.speed(4.0), 0.0);
  EXPECT_NEAR(p.distance(4.0), p.distance(3.5), 1e-12);
  EXPECT_NEAR(p.distance(-1.0), -8.0, 1e-12);
}

TEST(Scenario, WarpsAreDrawnInTheirRangesAndStreetHasNone) {
  for (uint64_t seed = 0; seed < 50; ++seed) {
    EXPECT_TRUE(scenarioStops(Scenario::kStreet, seed, 40.0).empty());
    EXPECT_TRUE(scenarioStops(Scenario::kMoversFromStart, seed, 40.0).empty());
    const std::vector<TimeWarp> stops = scenarioStops(Scenario::kJunctionStop, seed, 40.0);
    ASSERT_EQ(stops.size(), 1u);
    const TimeWarp& w = stops.front();
    ASSERT_TRUE(w.active());
    EXPECT_GE(w.wait, 5.0);
    EXPECT_LE(w.wait, 12.0);
    EXPECT_GE(w.t_stop - w.ramp, 2.0);  // the camera moves first: it can initialize before the stop
  }
  Scenario s;
  EXPECT_TRUE(parseScenario("junction_stop", &s));
  EXPECT_EQ(s, Scenario::kJunctionStop);
  EXPECT_FALSE(parseScenario("junction", &s));
}

// Scenario movers come on top of the level's: a street scene is unchanged,
// the movers-from-start scene has close crossers in view in the first 3 s,
// and the junction's traffic crosses 5-8 m ahead of the stopped camera.
TEST(Scenario, ScenesHaveTheirMovers) {
  const Layout layout = makeLayout(LayoutKind::kEcmd);
  const Trajectory street(MotionKind::kStreet, layout.body_nominal, 7);
  const Scene plain = Scene::build(DynamicLevel::kLow, 7, 30.0, street);
  const Scene same = Scene::build(DynamicLevel::kLow, 7, 30.0, street, Scenario::kStreet);
  ASSERT_EQ(plain.agents.size(), same.agents.size());
  for (size_t k = 0; k < plain.agents.size(); ++k) EXPECT_EQ(plain.agents[k].start, same.agents[k].start);

  const Scene start = Scene::build(DynamicLevel::kLow, 7, 30.0, street, Scenario::kMoversFromStart);
  int close_early = 0;
  for (size_t k = plain.agents.size(); k < start.agents.size(); ++k) {
    const Agent& a = start.agents[k];
    for (double t = 0.0; t <= 3.0; t += 0.1) {
      const Eigen::Vector3d rel = a.center(t) - street.at(t).p;
      if (rel.x() > 4.0 && rel.x() < 20.0 && std::abs(rel.y()) < 4.0) {
        ++close_early;
        break;
      }
    }
  }
  EXPECT_GE(close_early, 3);

  const std::vector<TimeWarp> stops = scenarioStops(Scenario::kJunctionStop, 7, 30.0);
  ASSERT_EQ(stops.size(), 1u);
  const TimeWarp& warp = stops.front();
  const Trajectory stopping(MotionKind::kStreet, layout.body_nominal, 7, stops);
  const Scene junction = Scene::build(DynamicLevel::kLow, 7, 30.0, stopping, Scenario::kJunctionStop);
  const double t_mid = warp.t_stop + 0.5 * warp.wait;
  const Eigen::Vector3d camera = stopping.at(t_mid).p;
  int crossing_ahead = 0, buses = 0;
  for (const Agent& a : junction.agents) {
    if (a.direction.y() == 0.0) continue;
    const double ahead = a.center(t_mid).x() - a.half_size.x() - camera.x();
    for (double t = warp.t_stop; t < warp.resumeTime(); t += 0.1) {
      if (ahead > 2.0 && ahead < 9.0 && std::abs(a.center(t).y()) < 5.0) {
        ++crossing_ahead;
        buses += a.kind == "bus_crossing";
        break;
      }
    }
    // Nothing crosses the ego lane when the camera drives through.
    if (a.kind != "pedestrian_crossing" && ahead > 0.0 && ahead < 12.0) {
      for (double t = warp.resumeTime(); t < 30.0; t += 0.05) {
        const Eigen::Vector3d rel = a.center(t) - stopping.at(t).p;
        const bool overlaps = std::abs(rel.x()) < a.half_size.x() + 2.5 && std::abs(rel.y()) < a.half_size.y() + 1.0;
        EXPECT_FALSE(overlaps) << a.kind << " at t = " << t;
        if (overlaps) break;
      }
    }
  }
  EXPECT_GE(crossing_ahead, 4);
  EXPECT_GE(crossing_ahead, static_cast<int>(warp.wait / 3.0));
  std::printf("junction seed 7: wait %.1f s, %d vehicles and pedestrians crossing ahead (%d buses)\n", warp.wait,
              crossing_ahead, buses);
}

TEST(SimOptions, ParsesTheDocumentedCommandLine) {
  const char* argv[] = {"e2vins_sim", "--layout", "viode", "--level", "mid", "--seed", "7", "--duration", "12.5",
                        "--out", "/tmp/x", "--motion", "rotation", "--imu-noise-free", "--no-events",
                        "--threads", "1"};
  SimOptions o;
  bool help = false;
  std::string error;
  ASSERT_TRUE(parseSimOptions(17, argv, &o, &help, &error)) << error;
  EXPECT_EQ(o.layout, LayoutKind::kViode);
  EXPECT_EQ(o.level, DynamicLevel::kMid);
  EXPECT_EQ(o.seed, 7u);
  EXPECT_DOUBLE_EQ(o.duration, 12.5);
  EXPECT_EQ(o.out_dir, "/tmp/x");
  EXPECT_EQ(o.motion, MotionKind::kRotation);
  EXPECT_TRUE(o.imu_noise_free);
  EXPECT_FALSE(o.events);
  EXPECT_EQ(o.threads, 1);
}

TEST(SimOptions, RejectsBadArgumentsWithOneLineNamingThem) {
  struct Case {
    std::vector<const char*> args;
    const char* names;
  };
  const std::vector<Case> cases = {
      {{"--layout", "kitti", "--level", "low", "--seed", "1", "--duration", "5", "--out", "d"}, "--layout"},
      {{"--layout", "ecmd", "--level", "extreme", "--seed", "1", "--duration", "5", "--out", "d"}, "--level"},
      {{"--layout", "ecmd", "--level", "low", "--seed", "-3", "--duration", "5", "--out", "d"}, "--seed"},
      {{"--layout", "ecmd", "--level", "low", "--seed", "1", "--duration", "abc", "--out", "d"}, "--duration"},
      {{"--layout", "ecmd", "--level", "low", "--seed", "1", "--duration", "0", "--out", "d"}, "--duration"},
      {{"--layout", "ecmd", "--level", "low", "--seed", "1", "--duration", "5"}, "--out"},
      {{"--layout", "ecmd", "--level", "low", "--seed", "1", "--duration", "5", "--out", "d", "--bogus"}, "--bogus"},
      {{"--layout", "ecmd", "--level", "low", "--seed", "1", "--duration", "5", "--out"}, "--out"},
      {{"--layout", "ecmd", "--level", "low", "--seed", "1", "--duration", "5", "--out", "d", "--scenario", "x"},
       "--scenario"},
      {{"--layout", "ecmd", "--level", "low", "--seed", "1", "--duration", "5", "--out", "d", "--scenario",
        "junction_stop", "--motion", "rotation"},
       "--scenario"},
  };
  for (const Case& c : cases) {
    std::vector<const char*> argv = {"e2vins_sim"};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    SimOptions o;
    bool help = false;
    std::string error;
    EXPECT_FALSE(parseSimOptions(static_cast<int>(argv.size()), argv.data(), &o, &help, &error)) << c.names;
    EXPECT_NE(error.find(c.names), std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace sim
}  // namespace e2vins
