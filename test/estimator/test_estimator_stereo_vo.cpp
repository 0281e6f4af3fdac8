// Stereo visual odometry (imu: 0, two cameras) on the synthetic sequence:
// no IMU sample reaches the estimator; the stereo baseline gives the scale.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "e2vins/estimator/estimator.h"
#include "synthetic_sequence.h"

using namespace e2vins;
using e2vins_test::SequenceSpec;
using e2vins_test::MotionState;
using e2vins_test::SyntheticSequence;

namespace {

EstimatorOptions deterministic() {
  EstimatorOptions o;
  o.deterministic = true;
  return o;
}

SequenceSpec stereoSpec() {
  SequenceSpec spec;
  spec.stereo_baseline = 0.12;
  return spec;
}

void makeVisualOnly(SyntheticSequence* seq) {
  seq->config().use_imu = false;
  seq->config().stereo_min_disparity = 0.0;  // every match (see StereoTracksWithMetricScale)
}

double pathLength(const std::vector<Eigen::Vector3d>& p) {
  double length = 0.0;
  for (size_t k = 1; k < p.size(); ++k) length += (p[k] - p[k - 1]).norm();
  return length;
}

}  // namespace

TEST(EstimatorStereoVo, MonocularWithoutImuIsRefusedAndStereoAccepted) {
  SyntheticSequence mono;
  mono.config().use_imu = false;
  mono.config().source_file = "mono.yaml";
  const std::string reason = unsupportedConfigReason(mono.config());
  EXPECT_NE(reason.find("mono.yaml"), std::string::npos) << reason;
  EXPECT_NE(reason.find("num_of_cam: 1"), std::string::npos) << reason;

  SyntheticSequence stereo(stereoSpec());
  makeVisualOnly(&stereo);
  EXPECT_EQ(unsupportedConfigReason(stereo.config()), "");
  // Two cameras at one place give no scale.
  stereo.config().cameras[1].body_T_cam = stereo.config().cameras[0].body_T_cam;
  EXPECT_NE(unsupportedConfigReason(stereo.config()).find("baseline"), std::string::npos);
}

TEST(EstimatorStereoVo, TracksSyntheticSequenceWithMetricScaleFromTheBaseline) {
  SyntheticSequence seq(stereoSpec());
  makeVisualOnly(&seq);
  Estimator est(seq.config(), deterministic());
  std::vector<Eigen::Vector3d> est_p, gt_p, gt_in_first_body;
  std::vector<std::string> resets;
  int frames = 0;
  bool first_frame_solved = false;
  const MotionState first = seq.motion().at(0.0);
  for (int k = 0; k * seq.imuDt() <= 16.0; ++k) {
    if (!seq.isFrame(k)) continue;  // no IMU
    const double t = k * seq.imuDt();
    const EstimatorResult r = est.processFrame(seq.frame(t));
    if (frames++ == 0) {
      first_frame_solved = r.pose_valid;
      EXPECT_TRUE(r.init_attempted && r.init_attempt.accepted) << r.init_attempt.message;
      // World = the first frame's body.
      EXPECT_LT(r.pose.p.norm(), 1e-12);
      EXPECT_LT(r.pose.q.angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
    }
    if (!r.reset_reason.empty()) resets.push_back(r.reset_reason);
    if (!r.pose_valid) continue;
    est_p.push_back(r.pose.p);
    const MotionState gt = seq.motion().at(t);
    gt_p.push_back(gt.p);
    gt_in_first_body.push_back(first.q.conjugate() * (gt.p - first.p));
  }
  EXPECT_TRUE(first_frame_solved) << "not initialized at the first frame";
  for (const auto& r : resets) ADD_FAILURE() << "reset: " << r;
  EXPECT_EQ(static_cast<int>(est_p.size()), frames);
  ASSERT_GT(est_p.size(), 150u);

  const double rmse = e2vins_test::alignedRmse(est_p, gt_p);
  const double scale = e2vins_test::similarityScale(est_p, gt_p);
  const double length_ratio = pathLength(est_p) / pathLength(gt_p);
  double max_drift = 0.0;  // in the first body frame, no alignment at all
  for (size_t k = 0; k < est_p.size(); ++k) max_drift = std::max(max_drift, (est_p[k] - gt_in_first_body[k]).norm());
  std::printf("stereo VO: %zu poses, path %.1f m, ATE RMSE %.4f m, scale %.4f, path length ratio %.4f, "
              "max error unaligned %.3f m\n",
              est_p.size(), pathLength(gt_p), rmse, scale, length_ratio, max_drift);
  EXPECT_LT(rmse, 0.01 * pathLength(gt_p));
  EXPECT_NEAR(length_ratio, 1.0, 0.02);
  EXPECT_NEAR(scale, 1.0, 0.02);
  EXPECT_LT(max_drift, 0.03 * pathLength(gt_p));
  // Velocities and biases are not estimated.
  EXPECT_EQ(est.latestAccBias().norm(), 0.0);
  EXPECT_EQ(est.latestGyroBias().norm(), 0.0);
  EXPECT_EQ(est.windowPoses().size(), static_cast<size_t>(seq.config().window_size));
  EXPECT_GT(est.landmarks().size(), 50u);
}

TEST(EstimatorStereoVo, LosingTheFeaturesResetsWithAReasonAndReinitializes) {
  SyntheticSequence seq(stereoSpec());
  makeVisualOnly(&seq);
  Estimator est(seq.config(), deterministic());
  std::vector<std::string> resets;
  bool valid_after_reset = false;
  Eigen::Vector3d last_before_reset = Eigen::Vector3d::Zero(), first_after_reset = Eigen::Vector3d::Zero();
  for (int k = 0; k * seq.imuDt() <= 6.0; ++k) {
    if (!seq.isFrame(k)) continue;
    const double t = k * seq.imuDt();
    FeatureFrame frame = seq.frame(t);
    // At 3 s the camera is covered for one frame: three features only.
    if (std::abs(t - 3.0) < 1e-9) frame.features.resize(3);
    const EstimatorResult r = est.processFrame(frame);
    if (!r.reset_reason.empty()) resets.push_back(r.reset_reason);
    if (r.pose_valid && resets.empty()) last_before_reset = r.pose.p;
    if (r.pose_valid && !resets.empty() && !valid_after_reset) {
      valid_after_reset = true;
      first_after_reset = r.pose.p;
    }
  }
  ASSERT_EQ(resets.size(), 1u);
  EXPECT_NE(resets[0].find("too few tracked features"), std::string::npos) << resets[0];
  EXPECT_TRUE(valid_after_reset);
  // The new start continues where the last solved pose was (0.1 s of motion away).
  EXPECT_LT((first_after_reset - last_before_reset).norm(), 1.0);
}
