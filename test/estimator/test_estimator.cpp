// The sliding-window estimator on a synthetic sequence (analytic motion, ring
// of landmarks, noisy IMU and pixels): initialization, accuracy against the
// truth, biases, IMU-rate propagation, determinism, failure handling.
// E2VINS_TEST_VERBOSE=1 prints progress.
#include <cstdlib>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "e2vins/estimator/estimator.h"
#include "e2vins/estimator/feature_manager.h"
#include "e2vins/estimator/so3.h"
#include "synthetic_sequence.h"

using namespace e2vins;
using e2vins_test::SequenceSpec;
using e2vins_test::SyntheticSequence;

namespace {

struct RunOutput {
  std::vector<EstimatorResult> results;
  std::vector<Eigen::Vector3d> est_p, gt_p;
  double init_time = -1;
  std::vector<std::string> resets;
  double path_length = 0;
};

RunOutput run(SyntheticSequence& seq, Estimator& est, double duration) {
  RunOutput out;
  const bool verbose = std::getenv("E2VINS_TEST_VERBOSE") != nullptr;
  for (int k = 0; k * seq.imuDt() <= duration; ++k) {
    est.addImu(seq.imu(k));
    if (!seq.isFrame(k)) continue;
    const double t = k * seq.imuDt();
    const EstimatorResult r = est.processFrame(seq.frame(t));
    out.results.push_back(r);
    if (verbose && r.init_attempted) std::printf("%s\n", describeInitAttempt(r.init_attempt).c_str());
    if (!r.reset_reason.empty()) out.resets.push_back(r.reset_reason);
    if (!r.pose_valid) continue;
    if (out.init_time < 0) out.init_time = t;
    out.est_p.push_back(r.pose.p);
    out.gt_p.push_back(seq.motion().at(t).p);
    if (verbose && out.est_p.size() % 10 == 0)
      std::printf("t=%.2f ATE so far %.4f m, ba %.3f bg %.4f, solve %.1f ms, %d features\n", t,
                  e2vins_test::alignedRmse(out.est_p, out.gt_p), est.latestAccBias().norm(),
                  est.latestGyroBias().norm(), r.solve_ms, r.features);
  }
  for (size_t k = 1; k < out.gt_p.size(); ++k) out.path_length += (out.gt_p[k] - out.gt_p[k - 1]).norm();
  return out;
}

EstimatorOptions deterministic() {
  EstimatorOptions o;
  o.deterministic = true;
  return o;
}

}  // namespace

TEST(Estimator, InitializesAndTracksSyntheticSequence) {
  SyntheticSequence seq;
  Estimator est(seq.config(), deterministic());
  const RunOutput out = run(seq, est, 16.0);
  for (const auto& r : out.resets) ADD_FAILURE() << "reset: " << r;
  ASSERT_GE(out.init_time, 0.0) << "never initialized";
  EXPECT_LT(out.init_time, 3.0);
  ASSERT_GT(out.est_p.size(), 120u);
  const double rmse = e2vins_test::alignedRmse(out.est_p, out.gt_p);
  RecordProperty("ate_rmse_m", std::to_string(rmse));
  std::printf("init at %.2f s, %zu poses, path %.1f m, ATE RMSE %.4f m (%.3f %% of path)\n", out.init_time,
              out.est_p.size(), out.path_length, rmse, 100 * rmse / out.path_length);
  EXPECT_LT(rmse, 0.005 * out.path_length);
  EXPECT_LT((est.latestGyroBias() - seq.spec().bg).norm(), 0.003);
  EXPECT_LT((est.latestAccBias() - seq.spec().ba).norm(), 0.1);
  EXPECT_NEAR(est.gravity().norm(), 9.81, 1e-9);
  const auto lms = est.landmarks();
  EXPECT_GT(lms.size(), 50u);
  for (const auto& kv : lms) EXPECT_TRUE(kv.second.allFinite());
  EXPECT_EQ(est.windowPoses().size(), static_cast<size_t>(seq.config().window_size));
  // Every feature in the window has a weight entry, and none other.
  EXPECT_FALSE(est.featureWeights().empty());
  for (const auto& kv : est.featureWeights()) EXPECT_EQ(kv.second.weight, 1.0);
}

TEST(Estimator, StereoTracksWithMetricScale) {
  SequenceSpec spec;
  spec.stereo_baseline = 0.12;
  SyntheticSequence seq(spec);
  ASSERT_TRUE(seq.config().stereo());
  // Every match: with 0.5 px noise on disparities of 4-8 px, a gate on the
  // measured disparity would keep the matches whose noise made them larger.
  seq.config().stereo_min_disparity = 0.0;
  Estimator est(seq.config(), deterministic());
  const RunOutput out = run(seq, est, 16.0);
  for (const auto& r : out.resets) ADD_FAILURE() << "reset: " << r;
  ASSERT_GT(out.est_p.size(), 120u);
  const double rmse = e2vins_test::alignedRmse(out.est_p, out.gt_p);
  SyntheticSequence mono_seq;
  Estimator mono(mono_seq.config(), deterministic());
  const RunOutput mono_out = run(mono_seq, mono, 16.0);
  const double mono_rmse = e2vins_test::alignedRmse(mono_out.est_p, mono_out.gt_p);
  std::printf("stereo ATE RMSE %.4f m, scale %.5f; mono %.4f m, scale %.5f\n", rmse, e2vins_test::similarityScale(out.est_p, out.gt_p), mono_rmse,
              e2vins_test::similarityScale(mono_out.est_p, mono_out.gt_p));
  // The baseline adds depth to every matched feature: a tighter trajectory
  // than mono on the same motion and noise (0.015 vs 0.020 m when written).
  EXPECT_LT(rmse, 0.9 * mono_rmse);
  EXPECT_NEAR(e2vins_test::similarityScale(out.est_p, out.gt_p), 1.0, 0.006);
  EXPECT_LT((est.latestGyroBias() - seq.spec().bg).norm(), 0.003);

  // One cam1 match in ten 15 px off: the outlier check drops those matches.
  spec.bad_match_every = 10;
  SyntheticSequence bad_seq(spec);
  bad_seq.config().stereo_min_disparity = 0.0;
  Estimator bad(bad_seq.config(), deterministic());
  const RunOutput bad_out = run(bad_seq, bad, 16.0);
  for (const auto& r : bad_out.resets) ADD_FAILURE() << "reset with bad matches: " << r;
  const double bad_rmse = e2vins_test::alignedRmse(bad_out.est_p, bad_out.gt_p);
  std::printf("stereo with 10 %% bad matches: ATE RMSE %.4f m, scale %.5f\n", bad_rmse,
              e2vins_test::similarityScale(bad_out.est_p, bad_out.gt_p));
  EXPECT_LT(bad_rmse, mono_rmse);
}

// A noisy camera (2 px) is not a failure: the outlier and misfit limits grow
// with the measured reprojection noise. With fixed 3 px limits this run reset
// on "IMU contradicts vision" (27 % of the features off by > 3 px).
TEST(Estimator, NoisyCameraDoesNotResetTheEstimator) {
  for (unsigned seed : {101u, 102u, 103u}) {
    SequenceSpec spec;
    spec.pixel_sigma_px = 2.0;
    spec.imu_noise = false;  // the IMU cannot be what is wrong
    spec.seed = seed;
    SyntheticSequence seq(spec);
    Estimator est(seq.config(), deterministic());
    const RunOutput out = run(seq, est, 16.0);
    for (const auto& r : out.resets) ADD_FAILURE() << "seed " << seed << ": reset: " << r;
    ASSERT_GT(out.est_p.size(), 120u);
    const double rmse = e2vins_test::alignedRmse(out.est_p, out.gt_p);
    std::printf("2 px noise, seed %u: ATE RMSE %.4f m (%.3f %% of path), %zu resets\n", seed, rmse,
                100 * rmse / out.path_length, out.resets.size());
    EXPECT_LT(rmse, 0.005 * out.path_length);
  }
}

TEST(Estimator, NoiseFreeSequenceIsRecoveredExactly) {
  SequenceSpec spec;
  spec.imu_noise = false;
  spec.pixel_sigma_px = 0.0;
  SyntheticSequence seq(spec);
  Estimator est(seq.config(), deterministic());
  const RunOutput out = run(seq, est, 6.0);
  ASSERT_GT(out.est_p.size(), 30u);
  EXPECT_TRUE(out.resets.empty());
  const double rmse = e2vins_test::alignedRmse(out.est_p, out.gt_p);
  std::printf("noise-free ATE RMSE %.2e m\n", rmse);
  EXPECT_LT(rmse, 1e-3);
}

TEST(Estimator, LatestPoseIsPropagatedAtImuRate) {
  SyntheticSequence seq;
  Estimator est(seq.config(), deterministic());
  run(seq, est, 8.0);
  ASSERT_TRUE(est.initialized());
  // Feed 0.08 s more IMU without a frame: the latest pose follows the truth.
  const int k0 = static_cast<int>(std::round(8.0 / seq.imuDt())) + 1;
  for (int k = k0; k < k0 + 16; ++k) est.addImu(seq.imu(k));
  const TimedPose p = est.latestPose();
  const double t = (k0 + 15) * seq.imuDt();
  EXPECT_NEAR(p.t, t, 1e-9);
  const auto windows = est.windowPoses();
  const auto truth_last_frame = seq.motion().at(windows.back().t);
  const auto truth_now = seq.motion().at(t);
  // Compare the motion since the last frame (removes the absolute gauge).
  const Eigen::Vector3d est_delta = windows.back().q.conjugate() * (p.p - windows.back().p);
  const Eigen::Vector3d true_delta = truth_last_frame.q.conjugate() * (truth_now.p - truth_last_frame.p);
  EXPECT_GT(true_delta.norm(), 0.05);
  EXPECT_LT((est_delta - true_delta).norm(), 0.02);
}

TEST(Estimator, DeterministicRunsAreBitIdentical) {
  std::vector<Eigen::Vector3d> a, b;
  for (auto* out : {&a, &b}) {
    SyntheticSequence seq;
    Estimator est(seq.config(), deterministic());
    *out = run(seq, est, 4.0).est_p;
  }
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k], b[k]) << "frame " << k;
}

TEST(Estimator, LosingAllFeaturesResetsWithReasonAndReinitializes) {
  SyntheticSequence seq;
  Estimator est(seq.config(), deterministic());
  const RunOutput before = run(seq, est, 4.0);
  ASSERT_TRUE(est.initialized());
  EstimatorResult last_before;
  for (const EstimatorResult& r : before.results)
    if (r.pose_valid) last_before = r;
  ASSERT_TRUE(last_before.pose_valid);
  int k = static_cast<int>(std::round(4.0 / seq.imuDt())) + 1;
  std::string reason;
  for (; reason.empty() && k < 2000; ++k) {
    est.addImu(seq.imu(k));
    if (!seq.isFrame(k)) continue;
    FeatureFrame empty;
    empty.t = k * seq.imuDt();
    reason = est.processFrame(empty).reset_reason;
  }
  EXPECT_NE(reason.find("too few tracked features"), std::string::npos) << reason;
  EXPECT_FALSE(est.initialized());
  EXPECT_TRUE(est.landmarks().empty());
  // Back to normal input: it initializes again, and the trajectory goes on
  // from the last pose given out before the reset (position and heading),
  // not from the origin of a new world.
  bool again = false;
  EstimatorResult first_again;
  for (int end = k + 600; k < end && !again; ++k) {
    est.addImu(seq.imu(k));
    if (!seq.isFrame(k)) continue;
    first_again = est.processFrame(seq.frame(k * seq.imuDt()));
    again = first_again.pose_valid;
  }
  ASSERT_TRUE(again);
  const double t_lost = last_before.pose.t, t_again = first_again.pose.t;
  // Truth: how far the camera went and turned between the two poses.
  const double travelled = (seq.motion().at(t_again).p - seq.motion().at(t_lost).p).norm();
  const double moved = (first_again.pose.p - last_before.pose.p).norm();
  const double turned = Eigen::AngleAxisd(last_before.pose.q.conjugate() * first_again.pose.q).angle();
  const double truth_turned =
      Eigen::AngleAxisd(seq.motion().at(t_lost).q.conjugate() * seq.motion().at(t_again).q).angle();
  std::printf("  lost at %.2f s, again at %.2f s: moved %.2f m (truth %.2f m), turned %.1f deg (truth %.1f deg)\n",
              t_lost, t_again, moved, travelled, turned * 180 / M_PI, truth_turned * 180 / M_PI);
  EXPECT_LT(moved, travelled + 1.0);
  EXPECT_LT(turned, truth_turned + 10.0 * M_PI / 180);
}

TEST(Estimator, RestartRunsAStreamThatJumpedBackLikeAFreshEstimator) {
  // Each sequence object draws its noise as it goes: one per run, same seed.
  SyntheticSequence seq, first_pass, replayed;
  Estimator fresh(seq.config(), deterministic());
  const RunOutput expected = run(seq, fresh, 4.0);
  Estimator est(seq.config(), deterministic());
  run(first_pass, est, 6.0);
  ASSERT_TRUE(est.initialized());
  // Without restart the replayed IMU would be refused as older than the last sample.
  est.restart();
  EXPECT_FALSE(est.initialized());
  const uint64_t dropped_before = est.droppedImu();
  const RunOutput replay = run(replayed, est, 4.0);
  EXPECT_EQ(est.droppedImu(), dropped_before);
  ASSERT_FALSE(expected.est_p.empty());
  EXPECT_EQ(replay.init_time, expected.init_time);
  ASSERT_EQ(replay.est_p.size(), expected.est_p.size());
  for (size_t k = 0; k < replay.est_p.size(); ++k) EXPECT_EQ(replay.est_p[k], expected.est_p[k]) << "frame " << k;
}

TEST(Estimator, BadInputIsRejectedWithoutCrashing) {
  SyntheticSequence seq;
  Estimator est(seq.config(), deterministic());
  ImuSample bad;
  bad.t = 0.0;
  bad.acc.x() = std::numeric_limits<double>::quiet_NaN();
  est.addImu(bad);
  EXPECT_EQ(est.droppedImu(), 1u);
  est.addImu(seq.imu(0));
  est.addImu(seq.imu(0));  // duplicate time
  EXPECT_EQ(est.droppedImu(), 2u);
  FeatureFrame f = seq.frame(0.0);
  f.features[0].x = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(est.processFrame(f));
  // A frame not after the previous one is skipped with a message.
  const EstimatorResult r = est.processFrame(seq.frame(0.0));
  EXPECT_NE(r.init_message.find("not after the previous frame"), std::string::npos);
}

// Every feature flagged as moving: initialization drops them all, unless
// the frames say that their dynamicity may not veto (maps made before the
// estimator had a velocity).
double initTimeWithAllFeaturesFlagged(bool may_veto) {
  SyntheticSequence seq;
  seq.config().dynamicity_mode = DynamicityMode::kEvents;
  Estimator est(seq.config(), deterministic());
  for (int k = 0; k * seq.imuDt() <= 4.0; ++k) {
    est.addImu(seq.imu(k));
    if (!seq.isFrame(k)) continue;
    const double t = k * seq.imuDt();
    FeatureFrame frame = seq.frame(t);
    for (FeatureObservation& o : frame.features) o.dynamicity = 1.0;
    frame.dynamicity_may_veto = may_veto;
    if (est.processFrame(frame).pose_valid) return t;
  }
  return -1.0;
}

TEST(Estimator, InitializationDropsFlaggedFeaturesOnlyWhenTheirDynamicityMayVeto) {
  EXPECT_LT(initTimeWithAllFeaturesFlagged(true), 0.0);
  const double t = initTimeWithAllFeaturesFlagged(false);
  EXPECT_GE(t, 0.0);
  EXPECT_LT(t, 3.0);
}

TEST(Estimator, WeightUpdateHookRunsAlternatingRounds) {
  SyntheticSequence seq;
  seq.config().dynamicity_mode = DynamicityMode::kResidual;
  seq.config().alternating_max_iter = 3;
  Estimator est(seq.config(), deterministic());
  int calls = 0;
  bool costs_sane = true;
  est.setWeightUpdate([&](const WeightRound& round, std::map<int64_t, FeatureWeightState>* w) {
    costs_sane &= round.round == calls % 3 && !round.residual_costs.empty();
    costs_sane &= round.final_cost <= round.initial_cost;
    for (const auto& kv : round.residual_costs)
      costs_sane &= std::isfinite(kv.second) && kv.second >= 0 && w->count(kv.first);
    ++calls;
    return true;  // always ask for another round
  });
  const RunOutput out = run(seq, est, 3.0);
  ASSERT_GE(out.init_time, 0.0);
  EXPECT_TRUE(costs_sane);
  int solved = 0;
  for (const auto& r : out.results)
    if (r.pose_valid) {
      ++solved;
      EXPECT_EQ(r.alternating_rounds, 3);
    }
  EXPECT_EQ(calls, 3 * solved);  // also after the last round
}

TEST(FeatureManager, TriangulatesExactObservations) {
  FeatureManager fm(10.0 / 376.0);
  WindowPoses poses;
  poses.R_bc << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  poses.t_bc = Eigen::Vector3d(0.05, 0, 0.02);
  const Eigen::Vector3d P_w(8.0, 1.0, 0.5);
  for (int k = 0; k < 4; ++k) {
    poses.p.emplace_back(0.0, 0.3 * k, 0.05 * k);
    poses.q.emplace_back(Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d P_c =
        poses.R_bc.transpose() * (poses.q[k].conjugate() * (P_w - poses.p[k]) - poses.t_bc);
    FeatureFrame f;
    FeatureObservation o;
    o.id = 42;
    o.x = P_c.x() / P_c.z();
    o.y = P_c.y() / P_c.z();
    f.features.push_back(o);
    fm.addFrame(k, f, 0.0);
  }
  fm.triangulate(poses);
  const FeatureTrack& tr = fm.tracks().at(42);
  ASSERT_GT(tr.inv_depth, 0.0);
  EXPECT_LT((FeatureManager::worldPoint(tr, poses) - P_w).norm(), 1e-9);
  // Dropping the oldest re-anchors at slot 1 with the same world point.
  fm.removeOldest(poses);
  WindowPoses shifted = poses;
  shifted.p.erase(shifted.p.begin());
  shifted.q.erase(shifted.q.begin());
  EXPECT_EQ(fm.tracks().at(42).start_frame, 0);
  EXPECT_LT((FeatureManager::worldPoint(fm.tracks().at(42), shifted) - P_w).norm(), 1e-9);
}

TEST(FeatureManager, TriangulatesFromTheStereoPairOfOneFrame) {
  FeatureManager fm(10.0 / 376.0);
  WindowPoses poses;
  poses.R_bc << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  poses.t_bc = Eigen::Vector3d(0.05, 0, 0.02);
  poses.has_cam1 = true;
  poses.R_bc1 = poses.R_bc;
  poses.t_bc1 = poses.t_bc + poses.R_bc * Eigen::Vector3d(0.1, 0, 0);
  poses.p.emplace_back(1.0, 2.0, 0.0);
  poses.q.emplace_back(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d P_w = poses.p[0] + poses.q[0] * Eigen::Vector3d(7.0, -1.0, 0.5);
  FeatureFrame f;
  for (int camera = 0; camera < 2; ++camera) {
    const Eigen::Vector3d& t_bc = camera == 0 ? poses.t_bc : poses.t_bc1;
    const Eigen::Vector3d P_c = poses.R_bc.transpose() * (poses.q[0].conjugate() * (P_w - poses.p[0]) - t_bc);
    FeatureObservation o;
    o.id = 7;
    o.camera = camera;
    o.x = P_c.x() / P_c.z();
    o.y = P_c.y() / P_c.z();
    f.features.push_back(o);
  }
  // A cam1 observation without a cam0 one is ignored.
  FeatureObservation orphan = f.features.back();
  orphan.id = 8;
  f.features.push_back(orphan);
  fm.addFrame(0, f, 0.0);
  EXPECT_EQ(fm.tracks().count(8), 0u);
  const FeatureTrack& tr = fm.tracks().at(7);
  ASSERT_TRUE(tr.obs[0].has_right);
  fm.triangulate(poses);
  ASSERT_GT(tr.inv_depth, 0.0);
  EXPECT_LT((FeatureManager::worldPoint(tr, poses) - P_w).norm(), 1e-9);
  // A gate above this match's disparity (0.1 m at 7 m: 0.014) leaves it out.
  FeatureManager gated(10.0 / 376.0);
  gated.setStereoGate(Eigen::Matrix3d::Identity(), 0.02);
  gated.addFrame(0, f, 0.0);
  EXPECT_FALSE(gated.tracks().at(7).obs[0].has_right);
  gated.setStereoGate(Eigen::Matrix3d::Identity(), 0.01);
  gated.addFrame(1, f, 0.0);
  EXPECT_TRUE(gated.tracks().at(7).obs[1].has_right);
  // Without the cam1 extrinsic one observation cannot be triangulated.
  FeatureManager mono(10.0 / 376.0);
  mono.addFrame(0, f, 0.0);
  poses.has_cam1 = false;
  mono.triangulate(poses);
  EXPECT_LE(mono.tracks().at(7).inv_depth, 0.0);
}

TEST(FeatureManager, KeyframeByParallax) {
  auto frameWithShift = [](double shift) {
    FeatureFrame f;
    for (int id = 0; id < 50; ++id) {
      FeatureObservation o;
      o.id = id;
      o.x = -0.5 + 0.02 * id + shift;
      o.y = 0.1;
      f.features.push_back(o);
    }
    return f;
  };
  FeatureManager fm(10.0 / 376.0);
  EXPECT_TRUE(fm.addFrame(0, frameWithShift(0.0), 0));
  EXPECT_TRUE(fm.addFrame(1, frameWithShift(0.001), 0));
  // Slots 0 -> 1 moved 0.4 px: slot 1 is not a keyframe.
  EXPECT_FALSE(fm.addFrame(2, frameWithShift(0.002), 0));
  FeatureManager fm2(10.0 / 376.0);
  fm2.addFrame(0, frameWithShift(0.0), 0);
  fm2.addFrame(1, frameWithShift(0.05), 0);  // ~19 px
  EXPECT_TRUE(fm2.addFrame(2, frameWithShift(0.06), 0));
  // Dropping the second newest keeps the tracks consecutive.
  fm2.removeSecondNewest(2);
  EXPECT_EQ(fm2.tracks().at(0).obs.size(), 2u);
  EXPECT_NEAR(fm2.tracks().at(0).obs[1].pt.x(), -0.5 + 0.06, 1e-12);
}

// Stated IMU noise 20x too small or too large (sigma) still gives the
// accuracy of the right one: the window's residuals correct it.
TEST(Estimator, MisstatedImuNoiseIsCorrectedFromTheData) {
  for (double stated : {0.05, 20.0}) {
    SyntheticSequence seq;
    Config config = seq.config();
    config.acc_n *= stated;
    config.gyr_n *= stated;
    config.acc_w *= stated;
    config.gyr_w *= stated;
    Estimator est(config, deterministic());
    const RunOutput out = run(seq, est, 16.0);
    for (const auto& r : out.resets) ADD_FAILURE() << "stated x" << stated << ": reset: " << r;
    ASSERT_GT(out.est_p.size(), 120u) << "stated x" << stated;
    const double rmse = e2vins_test::alignedRmse(out.est_p, out.gt_p);
    const double correction = out.results.back().imu_noise_sigma_scale;
    std::printf("stated noise x%g: corrected by x%.3g (ideal x%.3g), ATE %.4f m (%.3f %% of path)\n", stated,
                correction, 1 / stated, rmse, 100 * rmse / out.path_length);
    EXPECT_LT(rmse, 0.005 * out.path_length) << "stated x" << stated;
    // Within a factor 2.5 of the ideal: the visual weights are not exact either.
    EXPECT_LT(std::abs(std::log(correction * stated)), std::log(2.5)) << "stated x" << stated;
  }
}

// The structure check's parallax means pixels at VINS-Fusion's virtual focal
// of 460 on every sensor; the SfM outlier gate stays in real pixels.
TEST(Estimator, InitParallaxThresholdIsTheSameAngleAtEveryFocalLength) {
  auto withFocal = [](double focal) {
    SyntheticSequence seq;
    Config config = seq.config();
    e2vins::PinholeCamera::Params cam;
    cam.width = config.image_width;
    cam.height = config.image_height;
    cam.fx = cam.fy = focal;
    cam.cx = 0.5 * cam.width;
    cam.cy = 0.5 * cam.height;
    config.cameras[0].model = std::make_shared<e2vins::PinholeCamera>(cam);
    return Estimator(config, deterministic()).initOptions();
  };
  const InitOptions small = withFocal(250.0), large = withFocal(460.0);
  EXPECT_DOUBLE_EQ(small.min_parallax, large.min_parallax);
  EXPECT_NEAR(small.min_parallax * 460.0, 20.0, 1e-12);
  EXPECT_NEAR(small.max_reprojection_error * 250.0, 3.0, 1e-12);
  EXPECT_NEAR(large.max_reprojection_error * 460.0, 3.0, 1e-12);
}

// A rolling-shutter observation is moved back along its image velocity to
// the stamp: row v is read (v - H/2) / H * readout after it.
TEST(FeatureManager, RollingShutterObservationsMoveToTheStamp) {
  FeatureManager features(0.02);
  FeatureObservation top, middle;
  top.id = 1;
  top.v = 0.0;         // first row: read half a readout before the stamp
  top.x = 0.1;
  top.y = -0.2;
  top.vx = 2.0;        // normalized units per second
  top.vy = -1.0;
  middle = top;
  middle.id = 2;
  middle.v = 240.0;    // middle row: at the stamp
  features.setRollingShutter(0.02, 480);
  Eigen::Vector3d p = features.atStamp(top);
  EXPECT_NEAR(p.x(), 0.1 + 2.0 * 0.01, 1e-12);
  EXPECT_NEAR(p.y(), -0.2 - 1.0 * 0.01, 1e-12);
  EXPECT_NEAR((features.atStamp(middle) - Eigen::Vector3d(0.1, -0.2, 1.0)).norm(), 0.0, 1e-12);
  features.setRollingShutter(0.0, 480);
  EXPECT_NEAR((features.atStamp(top) - Eigen::Vector3d(0.1, -0.2, 1.0)).norm(), 0.0, 1e-12);
}

// A camera that stands still for 2 s initializes from the IMU at rest (no
// parallax there), holds its pose through the rest, and gets the metric
// scale from the IMU once it moves.
TEST(Estimator, InitializesAtRestAndTakesTheScaleFromTheFirstMotion) {
  SequenceSpec spec;
  spec.rest_s = 2.0;
  SyntheticSequence seq(spec);
  Estimator est(seq.config(), deterministic());
  const RunOutput out = run(seq, est, 14.0);
  for (const auto& r : out.resets) ADD_FAILURE() << "reset: " << r;
  ASSERT_GE(out.init_time, 0.0) << "never initialized";
  EXPECT_LE(out.init_time, 1.25);  // the first frame after 1 s at rest (10 Hz frames)
  bool from_rest = false;
  for (const auto& r : out.results)
    if (r.init_attempt.accepted) from_rest = r.init_attempt.message.find("at rest") != std::string::npos;
  EXPECT_TRUE(from_rest);
  // Still while at rest.
  for (size_t k = 0; k < out.results.size(); ++k) {
    const EstimatorResult& r = out.results[k];
    if (r.pose_valid && r.t < spec.rest_s) {
      EXPECT_LT((r.pose.p - out.est_p.front()).norm(), 0.01) << "t " << r.t;
    }
  }
  // Scale: the estimated path length against the truth over the motion.
  double est_path = 0.0;
  for (size_t k = 1; k < out.est_p.size(); ++k) est_path += (out.est_p[k] - out.est_p[k - 1]).norm();
  std::printf("init at %.2f s, path %.2f m (truth %.2f m), ATE %.4f m\n", out.init_time, est_path, out.path_length,
              e2vins_test::alignedRmse(out.est_p, out.gt_p));
  EXPECT_NEAR(est_path / out.path_length, 1.0, 0.03);
  EXPECT_LT(e2vins_test::alignedRmse(out.est_p, out.gt_p), 0.01 * out.path_length);
  EXPECT_LT((est.latestGyroBias() - seq.spec().bg).norm(), 0.003);
}

// A camera that sways for 2.5 s (7 px back and forth: too little parallax
// for structure from motion, no frame of it a keyframe), then stops: the
// window's frames all date from the sway, and only a frame kept from the
// start of the rest lets the rest test compare the tracks over 1 s of
// standstill (else it waits until the window spans 4 s and slides).
TEST(Estimator, InitializesAtRestSoonAfterAStopThatFollowsMotion) {
  SyntheticSequence seq;  // its config and camera only
  Estimator est(seq.config(), deterministic());
  const double stop_s = 2.5, sway_px = 7.0, sway_rate = 3.0;  // rad/s: up to 21 px/s
  const double dt = 0.005;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(40.0, 712.0), v(40.0, 440.0);
  std::vector<Eigen::Vector2d> corners;
  for (int i = 0; i < 60; ++i) corners.emplace_back(u(rng), v(rng));
  double init_time = -1.0;
  std::string init_message;
  for (int k = 0; k * dt <= stop_s + 3.0; ++k) {
    const double t = k * dt;
    const bool moving = t < stop_s;
    ImuSample m;
    m.t = t;
    m.acc = Eigen::Vector3d(moving ? 0.8 * std::sin(5.0 * t) : 0.0, 0.0, 9.81);
    m.gyr.setZero();
    est.addImu(m);
    if (k % 20 != 0) continue;  // 10 Hz frames
    FeatureFrame f;
    f.t = t;
    const double shift = sway_px * std::sin(sway_rate * std::min(t, stop_s));
    for (size_t i = 0; i < corners.size(); ++i) {
      FeatureObservation o;
      o.id = static_cast<int64_t>(i);
      o.u = corners[i].x() + shift;
      o.v = corners[i].y();
      o.x = (o.u - 376.0) / 376.0;
      o.y = (o.v - 240.0) / 376.0;
      o.vx = moving ? sway_px * sway_rate * std::cos(sway_rate * t) / 376.0 : 0.0;
      o.vy = 0.0;
      f.features.push_back(o);
    }
    const EstimatorResult r = est.processFrame(f);
    if (std::getenv("E2VINS_TEST_VERBOSE") && r.init_attempted)
      std::printf("t=%.2f at rest %d: %s\n", t, r.at_rest, describeInitAttempt(r.init_attempt).c_str());
    if (r.init_attempted && r.init_attempt.accepted && init_time < 0) {
      init_time = t;
      init_message = r.init_attempt.message;
    }
  }
  ASSERT_GE(init_time, 0.0) << "never initialized";
  EXPECT_NE(init_message.find("at rest"), std::string::npos) << init_message;
  // 1 s of rest is needed, counted from the first frame at rest.
  EXPECT_LE(init_time, stop_s + 1.25) << "initialized at " << init_time << " s: " << init_message;
}

TEST(Estimator, RestInitializationCanBeSwitchedOff) {
  SequenceSpec spec;
  spec.rest_s = 2.0;
  SyntheticSequence seq(spec);
  seq.config().init_from_rest = false;
  Estimator est(seq.config(), deterministic());
  const RunOutput out = run(seq, est, 5.0);
  ASSERT_GE(out.init_time, 0.0) << "never initialized";
  EXPECT_GT(out.init_time, spec.rest_s);  // structure from motion needs the motion
}
