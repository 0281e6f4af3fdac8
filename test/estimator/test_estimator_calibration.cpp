// Online calibration in the sliding window on the synthetic sequence. A
// constant time offset is only weakly observable (through changes of the
// motion within the window), so td moves toward the truth over tens of
// seconds; the extrinsic rotation converges, the translation (a few cm of
// lever arm against landmarks 6-12 m away) is barely observable and only
// checked for staying bounded.
#include <cstdlib>

#include <gtest/gtest.h>

#include "e2vins/estimator/estimator.h"
#include "e2vins/estimator/so3.h"
#include "synthetic_sequence.h"

using namespace e2vins;
using e2vins_test::SequenceSpec;
using e2vins_test::SyntheticSequence;

namespace {

// Runs the sequence; returns the number of resets.
int run(SyntheticSequence& seq, Estimator& est, double duration, std::vector<Eigen::Vector3d>* est_p,
        std::vector<Eigen::Vector3d>* gt_p) {
  int resets = 0;
  for (int k = 0; k * seq.imuDt() <= duration; ++k) {
    est.addImu(seq.imu(k));
    if (!seq.isFrame(k)) continue;
    const double t = k * seq.imuDt();
    const EstimatorResult r = est.processFrame(seq.frame(t));
    if (!r.reset_reason.empty()) ++resets;
    if (std::getenv("E2VINS_TEST_VERBOSE") && k % 200 == 0)
      std::printf("t=%.1f td %.5f ex t (%.3f %.3f %.3f)\n", t, est.td(), est.bodyTCam()(0, 3), est.bodyTCam()(1, 3),
                  est.bodyTCam()(2, 3));
    if (r.pose_valid) {
      est_p->push_back(r.pose.p);
      gt_p->push_back(seq.motion().at(t + seq.spec().td_true).p);
    }
  }
  return resets;
}

EstimatorOptions deterministic() {
  EstimatorOptions o;
  o.deterministic = true;
  return o;
}

}  // namespace

TEST(EstimatorCalibration, TimeOffsetMovesTowardTruth) {
  SequenceSpec spec;
  spec.td_true = 0.015;
  SyntheticSequence seq(spec);
  seq.config().estimate_td = true;
  seq.config().td = 0.0;
  Estimator est(seq.config(), deterministic());
  std::vector<Eigen::Vector3d> est_p, gt_p;
  EXPECT_EQ(run(seq, est, 20.0, &est_p, &gt_p), 0);
  ASSERT_GT(est_p.size(), 60u);
  std::printf("td estimate %.5f s (true %.5f), ATE %.4f m\n", est.td(), spec.td_true,
              e2vins_test::alignedRmse(est_p, gt_p));
  // Moved a good part of the way (measured: 0.0056 after 20 s), never past the truth.
  EXPECT_GT(est.td(), 0.3 * spec.td_true);
  EXPECT_LT(est.td(), spec.td_true + 0.002);
  EXPECT_LT(e2vins_test::alignedRmse(est_p, gt_p), 0.1);
}

TEST(EstimatorCalibration, ExtrinsicRotationIsRefinedFromAPerturbedGuess) {
  SyntheticSequence seq;
  const Eigen::Matrix3d R_true = seq.R_bc();
  const Eigen::Vector3d t_true = seq.t_bc();
  // Start 1.5 deg and 3 cm off.
  Eigen::Matrix4d guess = Eigen::Matrix4d::Identity();
  guess.block<3, 3>(0, 0) = R_true * so3::exp(Eigen::Vector3d(0.015, -0.018, 0.012)).toRotationMatrix();
  guess.block<3, 1>(0, 3) = t_true + Eigen::Vector3d(0.02, -0.02, 0.01);
  seq.config().cameras[0].body_T_cam = guess;
  seq.config().estimate_extrinsic = 1;
  Estimator est(seq.config(), deterministic());
  std::vector<Eigen::Vector3d> est_p, gt_p;
  run(seq, est, 16.0, &est_p, &gt_p);
  ASSERT_TRUE(est.initialized());
  const Eigen::Matrix4d T = est.bodyTCam();
  const double rot_err_deg =
      so3::log(Eigen::Quaterniond(R_true.transpose() * T.block<3, 3>(0, 0))).norm() * 180.0 / M_PI;
  const double trans_err = (T.block<3, 1>(0, 3) - t_true).norm();
  const double rot_err0 = so3::log(Eigen::Quaterniond(R_true.transpose() * guess.block<3, 3>(0, 0))).norm() * 180.0 / M_PI;
  std::printf("extrinsic error: rotation %.3f deg (start %.3f), translation %.4f m (start %.4f)\n", rot_err_deg,
              rot_err0, trans_err, (guess.block<3, 1>(0, 3) - t_true).norm());
  EXPECT_LT(rot_err_deg, 0.5 * rot_err0);
  EXPECT_LT(trans_err, 0.15);
  EXPECT_LT(e2vins_test::alignedRmse(est_p, gt_p), 0.1);
}
