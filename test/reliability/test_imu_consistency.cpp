// IMU-vs-vision consistency check (failure detection): reprojection errors
// of tracks against known geometry, and the misfit share that decides.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "e2vins/estimator/imu_consistency.h"
#include "e2vins/estimator/pose_manifold.h"

namespace e2vins {
namespace {

constexpr double kFocal = 400.0;

// Camera = body (identity extrinsic), looking along +z.
struct Scene {
  std::vector<std::vector<double>> poses;  // pose blocks by slot
  double extrinsic[7] = {0, 0, 0, 0, 0, 0, 1};

  void addSlot(const Eigen::Vector3d& p) {
    std::vector<double> x(7);
    writePose(p, Eigen::Quaterniond::Identity(), x.data());
    poses.push_back(x);
  }
  std::vector<const double*> blocks() const {
    std::vector<const double*> b;
    for (const auto& x : poses) b.push_back(x.data());
    return b;
  }
  // A track of landmark P seen from every slot, exactly, anchored at slot 0.
  FeatureTrack track(const Eigen::Vector3d& P) const {
    FeatureTrack f;
    for (const auto& x : poses) {
      const Eigen::Vector3d c = P - posePosition(x.data());
      TrackObservation o;
      o.pt = c / c.z();
      f.obs.push_back(o);
    }
    f.inv_depth = 1.0 / (P - posePosition(poses[0].data())).z();
    return f;
  }
};

TEST(ImuConsistency, ExactTrackReprojectsWithoutError) {
  Scene s;
  for (int k = 0; k < 5; ++k) s.addSlot(Eigen::Vector3d(0.3 * k, 0.0, 0.5 * k));
  const FeatureTrack f = s.track(Eigen::Vector3d(1.0, -0.5, 12.0));
  EXPECT_NEAR(meanReprojectionPx(f, s.blocks(), s.extrinsic, kFocal), 0.0, 1e-9);
}

TEST(ImuConsistency, ShiftedPoseGivesTheProjectedShiftInPixels) {
  // Landmark straight ahead at depth d; moving every later camera sideways
  // by delta (states the observations disagree with) moves its projection
  // by focal * delta / d pixels.
  Scene s;
  for (int k = 0; k < 4; ++k) s.addSlot(Eigen::Vector3d::Zero());
  const double d = 10.0, delta = 0.05;
  const FeatureTrack f = s.track(Eigen::Vector3d(0, 0, d));
  for (size_t k = 1; k < s.poses.size(); ++k) s.poses[k][0] += delta;
  EXPECT_NEAR(meanReprojectionPx(f, s.blocks(), s.extrinsic, kFocal), kFocal * delta / d, 1e-6);
}

TEST(ImuConsistency, TrackWithoutEvaluableObservationsIsNegative) {
  Scene s;
  s.addSlot(Eigen::Vector3d::Zero());
  FeatureTrack f = s.track(Eigen::Vector3d(0, 0, 5));
  EXPECT_LT(meanReprojectionPx(f, s.blocks(), s.extrinsic, kFocal), 0.0);  // one observation only
  f.obs.push_back(f.obs[0]);
  EXPECT_LT(meanReprojectionPx(f, s.blocks(), s.extrinsic, kFocal), 0.0);  // observation beyond the window
}

TEST(ImuConsistency, MisfitShareCountsFeaturesOffByMoreThanThreePixels) {
  const ImuVisionAgreement a = imuVisionAgreement({0.2, 0.5, 2.9, 3.1, 8.0, -1.0}, 3.0);
  EXPECT_EQ(a.features, 5);  // the negative one is skipped
  EXPECT_DOUBLE_EQ(a.misfit_share, 2.0 / 5.0);
}

TEST(ImuConsistency, MisfitLimitIsTheOneGiven) {
  // A noisier camera raises the limit (the estimator passes 2.5x its noise).
  const ImuVisionAgreement a = imuVisionAgreement({0.2, 0.5, 2.9, 3.1, 8.0, -1.0}, 6.0);
  EXPECT_DOUBLE_EQ(a.misfit_share, 1.0 / 5.0);
  std::string reason;
  std::vector<double> px(100, 7.0);
  EXPECT_TRUE(imuContradictsVision(imuVisionAgreement(px, 6.0), &reason));
  EXPECT_NE(reason.find("> 6 px"), std::string::npos) << reason;
}

TEST(ImuConsistency, DecidesOnTheShareWithEnoughFeatures) {
  std::string reason;
  // All of 100 features fitting: consistent.
  EXPECT_FALSE(imuContradictsVision(imuVisionAgreement(std::vector<double>(100, 0.5), 3.0), &reason));
  EXPECT_TRUE(reason.empty());
  // Most of them off by 10 px: contradiction, with a one-line reason.
  std::vector<double> px(100, 10.0);
  for (int i = 0; i < 10; ++i) px[i] = 0.5;
  EXPECT_TRUE(imuContradictsVision(imuVisionAgreement(px, 3.0), &reason));
  EXPECT_NE(reason.find("IMU contradicts vision (90 %"), std::string::npos) << reason;
  EXPECT_EQ(reason.find('\n'), std::string::npos);
  // The same share over a handful of features says too little.
  reason.clear();
  EXPECT_FALSE(imuContradictsVision(imuVisionAgreement({10.0, 10.0, 10.0, 0.5}, 3.0), &reason));
}

}  // namespace
}  // namespace e2vins
