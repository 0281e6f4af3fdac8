#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "e2vins/event_frontend/feature_dynamicity.h"

namespace e2vins {
namespace {

FeatureObservation feature(int64_t id, double u, double v, int camera = 0) {
  FeatureObservation f;
  f.id = id;
  f.u = u;
  f.v = v;
  f.camera = camera;
  return f;
}

TEST(FeatureDynamicity, PatchMeanIsClippedToTheImage) {
  cv::Mat map = cv::Mat::zeros(20, 20, CV_32F);
  map(cv::Rect(0, 0, 2, 2)).setTo(1.0f);
  EXPECT_NEAR(samplePatchMean(map, 0, 0, 1), 1.0, 1e-12);  // 2x2 patch inside
  EXPECT_NEAR(samplePatchMean(map, 1, 1, 1), 4.0 / 9.0, 1e-12);
  EXPECT_EQ(samplePatchMean(map, -10, 5, 2), 0.0);
  EXPECT_EQ(samplePatchMean(map, std::nan(""), 5, 2), 0.0);
}

TEST(FeatureDynamicity, MomentumSmoothsAlongTheTrackAndForgetsEndedTracks) {
  const double beta = 0.7;
  FeatureDynamicityTracker tracker(beta, 0);
  cv::Mat ones(30, 30, CV_32F, cv::Scalar(1.0f)), zeros = cv::Mat::zeros(30, 30, CV_32F);

  FeatureFrame f1;
  f1.features = {feature(1, 5, 5), feature(2, 10, 10)};
  tracker.update(ones, &f1);
  EXPECT_DOUBLE_EQ(f1.features[0].dynamicity, 1.0);  // first sample starts the track

  double expected = 1.0;
  for (int k = 0; k < 3; ++k) {
    FeatureFrame f;
    f.features = {feature(1, 6, 5), feature(2, 10, 11)};
    tracker.update(zeros, &f);
    expected = beta * expected;
    EXPECT_NEAR(f.features[0].dynamicity, expected, 1e-12);
  }
  // A frame without a map keeps the values.
  FeatureFrame no_map;
  no_map.features = {feature(1, 6, 5), feature(2, 10, 11, 1)};
  tracker.update(cv::Mat(), &no_map);
  EXPECT_NEAR(no_map.features[0].dynamicity, expected, 1e-12);
  EXPECT_NEAR(no_map.features[1].dynamicity, expected, 1e-12);  // seen by cam1 only: alive

  // Track 2 ends; when id 2 reappears it starts afresh.
  FeatureFrame f2;
  f2.features = {feature(1, 6, 5)};
  tracker.update(ones, &f2);
  EXPECT_NEAR(f2.features[0].dynamicity, beta * expected + (1 - beta), 1e-12);
  EXPECT_EQ(tracker.size(), 1u);
  double d;
  EXPECT_FALSE(tracker.value(2, &d));
  FeatureFrame f3;
  f3.features = {feature(2, 3, 3), feature(2, 3, 3, 1)};
  tracker.update(ones, &f3);
  EXPECT_DOUBLE_EQ(f3.features[0].dynamicity, 1.0);
  EXPECT_DOUBLE_EQ(f3.features[1].dynamicity, 1.0);  // stereo twin gets the same value
}

TEST(FeatureDynamicity, MomentumSuppressesNoise) {
  // Alternating noisy samples around 0.3: the smoothed value stays near 0.3.
  FeatureDynamicityTracker tracker(0.7, 0);
  cv::Mat hi(10, 10, CV_32F, cv::Scalar(0.6f)), lo = cv::Mat::zeros(10, 10, CV_32F);
  double last = 0;
  for (int k = 0; k < 40; ++k) {
    FeatureFrame f;
    f.features = {feature(7, 4, 4)};
    tracker.update(k % 2 ? hi : lo, &f);
    last = f.features[0].dynamicity;
  }
  EXPECT_NEAR(last, 0.3, 0.06);
}

}  // namespace
}  // namespace e2vins
