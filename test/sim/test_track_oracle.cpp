// The estimator fed ground-truth tracks (tools/track_oracle) on the
// simulator, against the true trajectory: with exact tracks and an exact
// IMU nothing but the estimator's own error is left, so it must be exact;
// with the simulated IMU noise what is left is the IMU-limited accuracy.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "e2vins/common/trajectory_alignment.h"
#include "track_oracle_run.h"

namespace e2vins {
namespace sim {
namespace {

struct Accuracy {
  double ate = 0.0;          // m, RMSE after the best rigid alignment (yaw and translation are free in VIO)
  double scale_error = 0.0;  // estimated path length over the true one, minus 1
  double path = 0.0;         // m
};

Accuracy accuracyOf(const TrackOracleResult& r) {
  Accuracy a;
  a.ate = alignedPositionRmse(alignPositions(r.estimated, r.truth, AlignmentKind::kRigid), r.estimated, r.truth);
  a.scale_error = 1.0 / alignPositions(r.estimated, r.truth, AlignmentKind::kSimilarity).scale - 1.0;
  for (size_t i = 1; i < r.truth.size(); ++i) a.path += (r.truth[i] - r.truth[i - 1]).norm();
  return a;
}

TrackOracleResult runOracle(bool imu_noise_free, const std::string& name) {
  SimOptions sim;
  sim.layout = LayoutKind::kEcmd;
  sim.level = DynamicLevel::kNone;
  sim.seed = 1;
  sim.duration = 20.0;
  sim.threads = 2;
  sim.imu_noise_free = imu_noise_free;
  sim.out_dir = (std::filesystem::temp_directory_path() / ("e2vins_test_track_oracle_" + name)).string();
  TrackOracleOptions options;
  options.truth_tracks = true;
  const TrackOracleResult result = runTrackOracle(sim, options);
  std::filesystem::remove_all(sim.out_dir);
  return result;
}

// Runs the oracle on truth tracks, checks that the run went through and
// measures it.
void runAndMeasure(bool imu_noise_free, const char* what, Accuracy* a) {
  const TrackOracleResult r = runOracle(imu_noise_free, imu_noise_free ? "exact_imu" : "noisy_imu");
  ASSERT_TRUE(r.initialized);
  EXPECT_EQ(r.resets, 0u);
  ASSERT_GT(r.estimated.size(), 150u);
  *a = accuracyOf(r);
  std::printf("%s: ATE %.4f m over %.0f m, scale %+.3f %%, %zu observations without a true point dropped\n", what,
              a->ate, a->path, 100 * a->scale_error, r.observations_dropped);
}

TEST(TrackOracle, TruthTracksAndExactImuGiveTheExactTrajectory) {
  Accuracy a;
  ASSERT_NO_FATAL_FAILURE(runAndMeasure(true, "truth tracks, exact IMU", &a));
  EXPECT_LT(a.ate, 0.01);  // 2 mm measured
  EXPECT_LT(std::abs(a.scale_error), 0.001);
}

TEST(TrackOracle, TruthTracksWithImuNoiseStayWithinOnePercent) {
  Accuracy a;
  ASSERT_NO_FATAL_FAILURE(runAndMeasure(false, "truth tracks, simulated IMU noise", &a));
  // Monocular scale comes from the IMU alone here; on the simulator's street
  // motion it is off by up to about 1 % over 20-60 s (doc/status.md).
  EXPECT_LT(a.ate, 0.01 * a.path);
  EXPECT_LT(std::abs(a.scale_error), 0.02);
}

}  // namespace
}  // namespace sim
}  // namespace e2vins
