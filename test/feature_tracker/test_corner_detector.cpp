// CornerDetector scores only the open tiles of the mask; its corners must be
// those cv::goodFeaturesToTrack finds with the same settings.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "e2vins/feature_tracker/corner_detector.h"
#include "tracker_test_util.h"

namespace e2vins {
namespace {

// A tracker-like mask: everything open except discs around `taken` points.
cv::Mat maskAround(const cv::Size& size, int taken, int radius, unsigned seed) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(255));
  cv::RNG rng(seed);
  for (int k = 0; k < taken; ++k)
    cv::circle(mask, cv::Point(rng.uniform(0, size.width), rng.uniform(0, size.height)), radius, cv::Scalar(0),
               cv::FILLED);
  return mask;
}

// Fraction of `a` with a point of `b` within 0.5 px.
double matchedFraction(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  if (a.empty()) return 1.0;
  int matched = 0;
  for (const auto& p : a)
    matched += std::any_of(b.begin(), b.end(), [&](const cv::Point2f& q) { return cv::norm(p - q) < 0.5; });
  return static_cast<double>(matched) / a.size();
}

struct Setting {
  int taken, max_corners, min_distance;
};

class CornerDetectorVsOpenCv : public testing::TestWithParam<Setting> {};

TEST_P(CornerDetectorVsOpenCv, FindsTheSameCorners) {
  const Setting s = GetParam();
  const cv::Mat gray = test::to8u(test::makeTexture(752, 480, 7));
  CornerDetector detector;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const cv::Mat mask = maskAround(gray.size(), s.taken, s.min_distance, seed);
    std::vector<cv::Point2f> expected, got;
    cv::goodFeaturesToTrack(gray, expected, s.max_corners, 0.01, s.min_distance, mask);
    detector.detect(gray, mask, s.max_corners, 0.01, s.min_distance, &got);  // buffers reused across seeds
    ASSERT_FALSE(expected.empty());
    EXPECT_EQ(got.size(), expected.size()) << "seed " << seed;
    // Ties in response may be ordered differently: compare as sets.
    EXPECT_GE(matchedFraction(expected, got), 0.97) << "seed " << seed;
    EXPECT_GE(matchedFraction(got, expected), 0.97) << "seed " << seed;
    for (const auto& p : got) EXPECT_NE(mask.at<uchar>(cvRound(p.y), cvRound(p.x)), 0) << "corner under the mask";
  }
}

INSTANTIATE_TEST_SUITE_P(Masks, CornerDetectorVsOpenCv,
                         testing::Values(Setting{0, 150, 30}, Setting{120, 30, 30}, Setting{140, 10, 20},
                                         Setting{60, 200, 1}));

TEST(CornerDetector, FullyMaskedImageGivesNoCorners) {
  const cv::Mat gray = test::to8u(test::makeTexture(346, 260, 3));
  CornerDetector detector;
  std::vector<cv::Point2f> corners{{1.0f, 1.0f}};
  detector.detect(gray, cv::Mat::zeros(gray.size(), CV_8UC1), 50, 0.01, 20, &corners);
  EXPECT_TRUE(corners.empty());
}

TEST(CornerDetector, FlatImageGivesNoCorners) {
  const cv::Mat gray(120, 160, CV_8UC1, cv::Scalar(128));
  CornerDetector detector;
  std::vector<cv::Point2f> corners;
  detector.detect(gray, cv::Mat(gray.size(), CV_8UC1, cv::Scalar(255)), 50, 0.01, 10, &corners);
  EXPECT_TRUE(corners.empty());
}

}  // namespace
}  // namespace e2vins
