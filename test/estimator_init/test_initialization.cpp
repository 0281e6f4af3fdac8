// End-to-end monocular VIO initialization on a synthetic window.
#include <gtest/gtest.h>

#include "e2vins/estimator/initialization.h"
#include "e2vins/estimator/sfm.h"
#include "synthetic_window.h"

namespace e2vins::test {
namespace {

double pathLength(const std::vector<Eigen::Vector3d>& p) {
  double length = 0.0;
  for (size_t k = 1; k < p.size(); ++k) length += (p[k] - p[k - 1]).norm();
  return length;
}

TEST(Initialization, RecoversMetricWindow) {
  WindowSpec spec;
  const SyntheticWindow w = makeWindow(spec);
  InitResult result;
  std::string reason;
  ASSERT_TRUE(initializeMonocularVio(w.frames, w.R_bc, w.t_bc, InitOptions(), &result, &reason))
      << reason;
  const AlignedTruth truth = alignTruth(w);
  const size_t n = w.frames.size();
  ASSERT_EQ(result.q_wb.size(), n);
  ASSERT_EQ(result.p_wb.size(), n);
  ASSERT_EQ(result.v_wb.size(), n);

  // Scale: against the SfM's own unit (the pair's camera baseline).
  std::vector<std::map<int64_t, Eigen::Vector2d>> features;
  for (const InitFrame& f : w.frames) features.push_back(f.features);
  SfmResult sfm;
  ASSERT_TRUE(solveWindowSfm(features, SfmOptions(), &sfm, &reason)) << reason;
  const auto cameraPosition = [&](int k) { return w.truth[k].p + w.truth[k].R * w.t_bc; };
  const double true_scale =
      (cameraPosition(sfm.partner_frame) - cameraPosition(sfm.reference_frame)).norm();
  const double scale_error = std::abs(result.scale / true_scale - 1.0);
  const double length_error = std::abs(pathLength(result.p_wb) / pathLength(truth.p_wb) - 1.0);

  // Gravity direction: seen from each body frame, estimated vs true "up".
  double worst_gravity = 0.0, worst_rotation = 0.0, worst_position = 0.0, worst_velocity = 0.0;
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d up_est = result.q_wb[k].conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up_true = truth.R_wb[k].transpose() * Eigen::Vector3d::UnitZ();
    worst_gravity = std::max(worst_gravity, std::acos(std::min(1.0, up_est.dot(up_true))) * 180 / M_PI);
    worst_rotation = std::max(worst_rotation, rotationAngleDeg(result.q_wb[k].toRotationMatrix(), truth.R_wb[k]));
    worst_position = std::max(worst_position, (result.p_wb[k] - truth.p_wb[k]).norm());
    worst_velocity = std::max(worst_velocity, (result.v_wb[k] - truth.v_wb[k]).norm());
  }
  std::vector<double> landmark_errors;
  for (const auto& [id, point] : result.landmarks)
    landmark_errors.push_back(
        (point - truth.R_aligned_from_world * (w.landmarks[id] - truth.origin)).norm());
  ASSERT_GT(landmark_errors.size(), 50u);
  std::nth_element(landmark_errors.begin(), landmark_errors.begin() + landmark_errors.size() / 2,
                   landmark_errors.end());
  const double median_landmark = landmark_errors[landmark_errors.size() / 2];
  const double bias_error = (result.gyro_bias - spec.gyro_bias).norm();

  std::printf("init: scale err %.3f %%, path length err %.3f %%, gravity %.4f deg, rotation %.4f deg,\n"
              "      position %.4f m, velocity %.4f m/s, gyro bias err %.5f rad/s, landmarks %zu "
              "(median err %.4f m), SfM rms %.3f px\n",
              100 * scale_error, 100 * length_error, worst_gravity, worst_rotation, worst_position,
              worst_velocity, bias_error, result.landmarks.size(), median_landmark,
              result.sfm_reprojection_rms * 460.0);
  EXPECT_LT(scale_error, 0.02);
  EXPECT_LT(length_error, 0.02);
  EXPECT_LT(worst_gravity, 1.0);
  EXPECT_LT(worst_rotation, 1.0);
  EXPECT_LT(worst_position, 0.05);
  EXPECT_LT(worst_velocity, 0.1);
  EXPECT_LT(bias_error, 0.005);
  EXPECT_LT(median_landmark, 0.15);
  EXPECT_EQ(result.gravity, Eigen::Vector3d(0, 0, InitOptions().g_norm));
  EXPECT_LT(result.p_wb[0].norm(), 1e-12);
  const Eigen::Matrix3d R0 = result.q_wb[0].toRotationMatrix();
  EXPECT_NEAR(std::atan2(R0(1, 0), R0(0, 0)), 0.0, 1e-9);
}

// Other noise draws and landmark layouts, 1 px noise, and a moving object
// covering 15 % of the features that outlier rejection must remove.
TEST(Initialization, RobustAcrossSeedsWithNoiseAndMovingObject) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    WindowSpec spec;
    spec.seed = seed;
    spec.pixel_noise = 1.0;
    spec.num_dynamic = 30;
    const SyntheticWindow w = makeWindow(spec);
    InitResult result;
    std::string reason;
    ASSERT_TRUE(initializeMonocularVio(w.frames, w.R_bc, w.t_bc, InitOptions(), &result, &reason))
        << "seed " << seed << ": " << reason;
    const AlignedTruth truth = alignTruth(w);
    double worst_position = 0.0, worst_gravity = 0.0;
    for (size_t k = 0; k < w.frames.size(); ++k) {
      worst_position = std::max(worst_position, (result.p_wb[k] - truth.p_wb[k]).norm());
      const Eigen::Vector3d up_est = result.q_wb[k].conjugate() * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d up_true = truth.R_wb[k].transpose() * Eigen::Vector3d::UnitZ();
      worst_gravity = std::max(worst_gravity, std::acos(std::min(1.0, up_est.dot(up_true))) * 180 / M_PI);
    }
    const double length_error = std::abs(pathLength(result.p_wb) / pathLength(truth.p_wb) - 1.0);
    int dynamic_kept = 0;
    for (const auto& entry : result.landmarks) dynamic_kept += entry.first < spec.num_dynamic;
    std::printf("seed %u: path length err %.3f %%, gravity %.3f deg, position %.4f m, bias err %.5f,"
                " dynamic landmarks kept %d/%d\n",
                seed, 100 * length_error, worst_gravity, worst_position,
                (result.gyro_bias - spec.gyro_bias).norm(), dynamic_kept, spec.num_dynamic);
    EXPECT_LT(length_error, 0.02) << "seed " << seed;
    EXPECT_LT(worst_gravity, 1.0) << "seed " << seed;
    EXPECT_LT(worst_position, 0.05) << "seed " << seed;
    EXPECT_LT((result.gyro_bias - spec.gyro_bias).norm(), 0.005) << "seed " << seed;
    EXPECT_LT(dynamic_kept, spec.num_dynamic / 3) << "seed " << seed;
  }
}

// The reported relative sigma of the scale agrees with the spread of the
// actual scale errors over noise draws, whether the pixel noise or the IMU
// noise dominates.
struct NoiseCase {
  double pixel, acc, gyr;
};
class ScaleSigma : public ::testing::TestWithParam<NoiseCase> {};

TEST_P(ScaleSigma, MatchesMonteCarlo) {
  double sum_z2 = 0.0, sum_err2 = 0.0, sum_sigma = 0.0;
  int n = 0;
  InitOptions options;
  options.max_scale_rel_sigma = 1e9;  // measure, do not refuse
  for (unsigned seed = 1; seed <= 30; ++seed) {
    WindowSpec spec;
    spec.seed = seed;
    spec.pixel_noise = GetParam().pixel;
    spec.acc_noise = GetParam().acc;
    spec.gyr_noise = GetParam().gyr;
    const SyntheticWindow w = makeWindow(spec);
    InitResult result;
    std::string reason;
    if (!initializeMonocularVio(w.frames, w.R_bc, w.t_bc, options, &result, &reason)) continue;
    const AlignedTruth truth = alignTruth(w);
    const double err = pathLength(result.p_wb) / pathLength(truth.p_wb) - 1.0;
    const double sigma = result.diagnostics.scale_rel_sigma;
    sum_z2 += (err / sigma) * (err / sigma);
    sum_err2 += err * err;
    sum_sigma += sigma;
    ++n;
  }
  ASSERT_GE(n, 27);
  const double rms_z = std::sqrt(sum_z2 / n);
  std::printf("scale (pixel %.1f px, acc %.2f m/s^2): rms error %.3f %%, mean reported sigma %.3f %%, "
              "rms z %.2f over %d windows\n",
              GetParam().pixel, GetParam().acc, 100 * std::sqrt(sum_err2 / n), 100 * sum_sigma / n, rms_z, n);
  EXPECT_GT(rms_z, 0.5);
  EXPECT_LT(rms_z, 1.5);
}
INSTANTIATE_TEST_SUITE_P(NoiseCases, ScaleSigma,
                         ::testing::Values(NoiseCase{1.5, 0.05, 0.002}, NoiseCase{0.3, 0.3, 0.002}));

// Straight driving at constant velocity leaves the metric scale
// unobservable: the attempt is refused with that reason, and with the same
// landmarks and noise a swaying window is accepted.
TEST(Initialization, ConstantVelocityWindowIsRefusedAsUnobservable) {
  WindowSpec spec;
  spec.sway = false;
  spec.pixel_noise = 1.0;
  spec.acc_noise = 0.05;
  spec.gyr_noise = 0.002;
  const SyntheticWindow straight = makeWindow(spec);
  InitResult result;
  std::string reason;
  EXPECT_FALSE(initializeMonocularVio(straight.frames, straight.R_bc, straight.t_bc, InitOptions(), &result, &reason));
  std::printf("constant velocity: %s (sigma %.3f)\n", reason.c_str(), result.diagnostics.scale_rel_sigma);
  EXPECT_TRUE(reason.find("scale not observable") != std::string::npos ||
              reason.find("ill-conditioned") != std::string::npos ||
              reason.find("implausible") != std::string::npos)
      << reason;
  EXPECT_LT(result.diagnostics.acc_excitation, 0.2);

  spec.sway = true;
  const SyntheticWindow swaying = makeWindow(spec);
  ASSERT_TRUE(initializeMonocularVio(swaying.frames, swaying.R_bc, swaying.t_bc, InitOptions(), &result, &reason))
      << reason;
  EXPECT_LT(result.diagnostics.scale_rel_sigma, InitOptions().max_scale_rel_sigma);
  EXPECT_GT(result.diagnostics.acc_excitation, 0.5);
  EXPECT_TRUE(result.diagnostics.refused_at.empty());
}

// When most features sit on one braking object, the SfM's dominant motion
// is relative to it, which the IMU contradicts: the attempt must be refused
// rather than accepted with a wrong scale or gravity. A rigid mover's
// constant velocity cannot be told from a static scene with IMU and camera
// alone, and its constant deceleration only through the gravity magnitude
// (indistinguishable from accelerometer bias below the 0.5 m/s^2 gate):
// braking at 4 m/s^2 is refused here; gentler movers are for the
// dynamicity cues to keep out of the window.
TEST(Initialization, MoverDominatedWindowIsRefused) {
  int refused = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    WindowSpec spec;
    spec.seed = seed;
    spec.num_landmarks = 200;
    spec.num_dynamic = 150;
    spec.dynamic_velocity = Eigen::Vector3d(1.5, 2.5, 0.2);
    spec.dynamic_acceleration = Eigen::Vector3d(-1.5, -3.7, 0.0);
    spec.pixel_noise = 0.5;
    spec.acc_noise = 0.05;
    spec.gyr_noise = 0.002;
    const SyntheticWindow w = makeWindow(spec);
    InitResult result;
    std::string reason;
    const bool ok = initializeMonocularVio(w.frames, w.R_bc, w.t_bc, InitOptions(), &result, &reason);
    double length_error = 0.0;
    if (ok) length_error = std::abs(pathLength(result.p_wb) / pathLength(alignTruth(w).p_wb) - 1.0);
    std::printf("seed %u, 75 %% of the features on a mover: %s%s (path length error %.1f %%, scale sigma %.1f %%, "
                "free gravity %.2f, SfM rms %.2f px@460)\n",
                seed, ok ? "accepted" : "refused at ", result.diagnostics.refused_at.c_str(), 100 * length_error,
                100 * result.diagnostics.scale_rel_sigma, result.diagnostics.free_gravity_norm,
                result.sfm_reprojection_rms * 460);
    if (!ok) std::printf("  %s\n", reason.c_str());
    EXPECT_FALSE(ok) << "seed " << seed << ": accepted with a path length error of " << 100 * length_error << " %";
    refused += !ok;
  }
  EXPECT_EQ(refused, 5);
}

TEST(Initialization, PureRotationFailsWithReason) {
  WindowSpec spec;
  spec.translate = false;
  spec.rotation_amplitude = 3.0;  // plenty of raw image motion, no translation
  const SyntheticWindow w = makeWindow(spec);
  InitResult result;
  std::string reason;
  EXPECT_FALSE(initializeMonocularVio(w.frames, w.R_bc, w.t_bc, InitOptions(), &result, &reason));
  std::printf("pure rotation: %s\n", reason.c_str());
  EXPECT_NE(reason.find("rotation"), std::string::npos) << reason;
}

TEST(Initialization, SmallRotationWithoutTranslationReportsParallax) {
  WindowSpec spec;
  spec.translate = false;
  spec.rotation_amplitude = 0.2;
  const SyntheticWindow w = makeWindow(spec);
  InitResult result;
  std::string reason;
  EXPECT_FALSE(initializeMonocularVio(w.frames, w.R_bc, w.t_bc, InitOptions(), &result, &reason));
  EXPECT_NE(reason.find("parallax"), std::string::npos) << reason;
}

TEST(Initialization, TooFewFeaturesFails) {
  WindowSpec spec;
  spec.num_landmarks = 12;
  const SyntheticWindow w = makeWindow(spec);
  InitResult result;
  std::string reason;
  EXPECT_FALSE(initializeMonocularVio(w.frames, w.R_bc, w.t_bc, InitOptions(), &result, &reason));
  EXPECT_NE(reason.find("too few features"), std::string::npos) << reason;
}

TEST(Initialization, MissingPreintegrationFails) {
  WindowSpec spec;
  SyntheticWindow w = makeWindow(spec);
  w.frames[4].preintegration.reset();
  InitResult result;
  std::string reason;
  EXPECT_FALSE(initializeMonocularVio(w.frames, w.R_bc, w.t_bc, InitOptions(), &result, &reason));
  EXPECT_NE(reason.find("frame 4"), std::string::npos) << reason;
}

TEST(Initialization, WrongExtrinsicRotationIsRejected) {
  WindowSpec spec;
  const SyntheticWindow w = makeWindow(spec);
  InitResult result;
  std::string reason;
  EXPECT_FALSE(initializeMonocularVio(w.frames, 2.0 * w.R_bc, w.t_bc, InitOptions(), &result, &reason));
  EXPECT_NE(reason.find("R_bc"), std::string::npos) << reason;
  EXPECT_FALSE(initializeMonocularVio({}, w.R_bc, w.t_bc, InitOptions(), &result, &reason));
  EXPECT_NE(reason.find("at least 3 frames"), std::string::npos) << reason;
}

}  // namespace
}  // namespace e2vins::test
