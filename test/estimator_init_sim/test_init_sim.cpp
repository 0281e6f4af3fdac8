// Initialization on simulator data: the simulator's ROS-free core
// renders a few seconds of a level-none street drive, the KLT tracker and the
// estimator run on it until the first initialized window, and the
// initializer's result on that window is judged: initialized by 3 s after
// the start of motion, gravity direction within 1 deg, scale within 2 %.
//
// With the simulator's noisy IMU the metric scale of a ~2 s window is only
// known to a few percent even from perfect vision (the accelerometer noise
// alone moves it by ~2 % rms), so the scale is compared with the ORACLE: the
// same alignment code fed with the true poses of the same window and the same
// IMU samples. The bound then measures what the initializer loses to vision.
// On a noise-free IMU the oracle is the truth, and the scale is compared with
// the truth directly.
#include <gtest/gtest.h>

#include <cstdio>
#include <ostream>
#include <string>

#include "exact_pose_alignment.h"
#include "init_sim_run.h"
#include "initializer_replay.h"
#include "window_metrics.h"

namespace e2vins {
namespace {

using init_sim::WindowScale;

constexpr double kMaxInitDelay = 3.0;     // s after the start of motion
constexpr double kMaxGravityDeg = 1.0;
constexpr double kMaxScaleError = 0.02;   // relative
constexpr double kSimDuration = 4.0;      // s: room for the 3 s plus the window's first frames
// With exact poses and a noise-free IMU only the integration error of the
// preintegration (200 Hz midpoint rule, interpolated frame boundaries) is left.
constexpr double kOracleScaleTolerance = 1e-3;
constexpr double kOracleGravityToleranceDeg = 0.01;

struct Case {
  sim::LayoutKind layout;
  uint64_t seed;
  bool imu_noise_free;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << sim::toString(c.layout) << " seed " << c.seed << (c.imu_noise_free ? " noise-free IMU" : "");
}

std::string caseName(const testing::TestParamInfo<Case>& info) {
  return std::string(sim::toString(info.param.layout)) + "_seed" + std::to_string(info.param.seed);
}

struct Figures {
  double motion_start = 0.0;
  init_sim::InitOutcome estimator;        // first initialized window of the estimator
  init_sim::InitializerReplay initializer;  // the initializer's own result on it
  init_sim::ExactPoseAlignment oracle;    // the alignment with the true poses
  WindowScale scale, oracle_scale, estimator_scale;
  double gravity_deg = 0.0, estimator_gravity_deg = 0.0;
};

// Simulates the case, runs the estimator to its first window, replays the
// initializer and the exact-pose alignment on it, and prints every figure.
Figures runCase(const Case& c) {
  sim::SimOptions options;
  options.layout = c.layout;
  options.level = sim::DynamicLevel::kNone;
  options.seed = c.seed;
  options.duration = kSimDuration;
  options.imu_noise_free = c.imu_noise_free;
  options.events = false;
  options.threads = 1;
  sim::SequenceGenerator gen(options);
  const init_sim::Recording recording = init_sim::record(&gen);
  const Config config = init_sim::simConfig(gen);
  const sim::Trajectory& truth = gen.trajectory();

  Figures f;
  f.motion_start = recording.motion_start;
  f.estimator = init_sim::runUntilInitialized(recording, config);
  if (!f.estimator.initialized) return f;
  std::vector<double> times;
  for (const FeatureFrame& frame : f.estimator.aligned_frames) times.push_back(frame.t);
  f.initializer = init_sim::replayInitializer(f.estimator.aligned_frames, recording.imu, config);
  f.oracle = init_sim::alignExactPoses(times, recording.imu, truth, config);
  if (f.initializer.ok) {
    f.scale = init_sim::windowScale(f.initializer.window, truth);
    f.gravity_deg = init_sim::gravityErrorDeg(f.initializer.window, truth);
  }
  if (f.oracle.ok) f.oracle_scale = init_sim::windowScale(f.oracle.window, truth);
  f.estimator_scale = init_sim::windowScale(f.estimator.window, truth);
  f.estimator_gravity_deg = init_sim::gravityErrorDeg(f.estimator.window, truth);
  std::printf("[ init ] %s seed %llu%s: motion from %.2f s, initialized at %.2f s on %zu frames (%.2f m, SfM rms %.2f px); "
              "initializer scale %.4f, oracle %.5f, ratio %.4f, gravity %.3f deg, oracle %.4f deg; "
              "after the first solve scale %.4f, gravity %.3f deg\n",
              sim::toString(c.layout), static_cast<unsigned long long>(c.seed),
              c.imu_noise_free ? " (noise-free IMU)" : "", f.motion_start, f.estimator.init_time, times.size(),
              f.oracle_scale.span, f.initializer.sfm_rms_px, f.scale.scale, f.oracle_scale.scale,
              f.scale.scale / f.oracle_scale.scale, f.gravity_deg, f.oracle.gravity_error_deg, f.estimator_scale.scale, f.estimator_gravity_deg);
  return f;
}

// Checks shared by both suites: initialized in time and without a reset,
// the replays succeeded, gravity within the bound.
void expectInitializedInTime(const Figures& f) {
  ASSERT_GE(f.motion_start, 0.0) << "the simulated body never moved";
  ASSERT_TRUE(f.estimator.initialized) << "no initialization within " << kSimDuration
                                       << " s; last reason: " << f.estimator.last_init_message;
  EXPECT_LE(f.estimator.init_time - f.motion_start, kMaxInitDelay)
      << "initialized only at t = " << f.estimator.init_time << " s, motion from " << f.motion_start << " s";
  for (const std::string& reset : f.estimator.resets) ADD_FAILURE() << "reset before initializing, " << reset;
  ASSERT_TRUE(f.initializer.ok) << "the initializer, replayed on the estimator's window, failed: "
                                << f.initializer.reason;
  ASSERT_TRUE(f.oracle.ok) << "alignment with the true poses failed: " << f.oracle.reason;
  ASSERT_GT(f.scale.span, 0.5) << "window too short to judge scale";
  EXPECT_LT(f.gravity_deg, kMaxGravityDeg) << "initializer's gravity direction off by " << f.gravity_deg << " deg";
  EXPECT_LT(f.estimator_gravity_deg, kMaxGravityDeg)
      << "gravity direction after the first solve off by " << f.estimator_gravity_deg << " deg";
}

class InitOnSimulator : public testing::TestWithParam<Case> {};

TEST_P(InitOnSimulator, By3sGravityWithin1DegreeScaleWithin2PercentOfExactPoseAlignment) {
  const Figures f = runCase(GetParam());
  expectInitializedInTime(f);
  if (HasFatalFailure()) return;
  EXPECT_NEAR(f.scale.scale / f.oracle_scale.scale, 1.0, kMaxScaleError)
      << "initializer scale " << f.scale.scale << " vs " << f.oracle_scale.scale
      << " from the true poses of the same " << f.scale.span << " m window and the same IMU";
  RecordProperty("scale", std::to_string(f.scale.scale));
  RecordProperty("oracle_scale", std::to_string(f.oracle_scale.scale));
  RecordProperty("gravity_deg", std::to_string(f.gravity_deg));
}

INSTANTIATE_TEST_SUITE_P(LevelNone, InitOnSimulator,
                         testing::Values(Case{sim::LayoutKind::kEcmd, 1, false}, Case{sim::LayoutKind::kEcmd, 2, false},
                                         Case{sim::LayoutKind::kEcmd, 3, false}, Case{sim::LayoutKind::kViode, 1, false},
                                         Case{sim::LayoutKind::kViode, 2, false},
                                         Case{sim::LayoutKind::kViode, 3, false}),
                         caseName);

class InitNoiseFreeImu : public testing::TestWithParam<Case> {};

TEST_P(InitNoiseFreeImu, By3sGravityWithin1DegreeScaleWithin2PercentOfTruth) {
  const Figures f = runCase(GetParam());
  expectInitializedInTime(f);
  if (HasFatalFailure()) return;
  // The oracle of the other suite is the truth here, or it is no oracle.
  EXPECT_NEAR(f.oracle_scale.scale, 1.0, kOracleScaleTolerance) << "exact-pose alignment scale";
  EXPECT_LT(f.oracle.gravity_error_deg, kOracleGravityToleranceDeg) << "exact-pose alignment gravity";
  EXPECT_NEAR(f.scale.scale, 1.0, kMaxScaleError)
      << "initializer's estimated / true scale over a " << f.scale.span << " m window";
  RecordProperty("scale", std::to_string(f.scale.scale));
  RecordProperty("gravity_deg", std::to_string(f.gravity_deg));
}

INSTANTIATE_TEST_SUITE_P(LevelNone, InitNoiseFreeImu,
                         testing::Values(Case{sim::LayoutKind::kEcmd, 1, true}, Case{sim::LayoutKind::kViode, 1, true}),
                         caseName);

}  // namespace
}  // namespace e2vins
