#include <cmath>

#include <gtest/gtest.h>

#include "e2vins/feature_tracker/stereo_image_buffer.h"

namespace e2vins {
namespace {

// A 1x1 image whose value tells which one came back.
cv::Mat tagged(int value) { return cv::Mat(1, 1, CV_8UC1, cv::Scalar(value)); }
int tagOf(const cv::Mat& image) { return image.at<uchar>(0, 0); }

TEST(StereoImageBuffer, PairsWithinTheTolerance) {
  StereoImageBuffer buffer(1e-3);
  ASSERT_TRUE(buffer.addRight(10.0004, tagged(1)));
  ASSERT_TRUE(buffer.addRight(10.0500, tagged(2)));
  const cv::Mat first = buffer.takeFor(10.0);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(tagOf(first), 1);
  // 2 ms off is another frame: no pair, and the right image still waits.
  EXPECT_TRUE(buffer.takeFor(10.048).empty());
  EXPECT_EQ(buffer.size(), 1u);
  EXPECT_EQ(tagOf(buffer.takeFor(10.05)), 2);
  EXPECT_EQ(buffer.takeDiscardedCount(), 0u);
}

TEST(StereoImageBuffer, OlderRightImagesAreDiscardedAndCounted) {
  StereoImageBuffer buffer;
  buffer.addRight(1.00, tagged(1));
  buffer.addRight(1.05, tagged(2));  // its left image never comes
  buffer.addRight(1.10, tagged(3));
  EXPECT_EQ(tagOf(buffer.takeFor(1.00)), 1);
  EXPECT_EQ(tagOf(buffer.takeFor(1.10)), 3);
  EXPECT_EQ(buffer.takeDiscardedCount(), 1u);
  EXPECT_EQ(buffer.takeDiscardedCount(), 0u);  // taken
}

TEST(StereoImageBuffer, KnowsWhenARightImageCanNoLongerCome) {
  StereoImageBuffer buffer;
  EXPECT_TRUE(buffer.mayStillArrive(5.0));  // nothing seen yet
  buffer.addRight(4.95, tagged(1));
  EXPECT_TRUE(buffer.mayStillArrive(5.0));
  buffer.addRight(5.0005, tagged(2));
  EXPECT_TRUE(buffer.mayStillArrive(5.0));  // within the tolerance: it is the one
  buffer.addRight(5.05, tagged(3));
  EXPECT_FALSE(buffer.mayStillArrive(5.0));
  EXPECT_TRUE(buffer.mayStillArrive(5.05));
}

TEST(StereoImageBuffer, OutOfOrderIsRefusedJumpBackRestarts) {
  StereoImageBuffer buffer(1e-3, 30, 1.0);
  EXPECT_TRUE(buffer.addRight(20.0, tagged(1)));
  EXPECT_FALSE(buffer.addRight(20.0, tagged(2)));   // duplicate
  EXPECT_FALSE(buffer.addRight(19.5, tagged(3)));   // a little back
  EXPECT_FALSE(buffer.addRight(std::nan(""), tagged(4)));
  EXPECT_EQ(buffer.size(), 1u);
  EXPECT_TRUE(buffer.addRight(2.0, tagged(5)));     // bag looped
  EXPECT_EQ(buffer.size(), 1u);
  EXPECT_EQ(buffer.takeDiscardedCount(), 1u);       // the one of t=20
  EXPECT_EQ(tagOf(buffer.takeFor(2.0)), 5);
}

TEST(StereoImageBuffer, CapacityBoundsTheWait) {
  StereoImageBuffer buffer(1e-3, 3);
  for (int i = 0; i < 5; ++i) buffer.addRight(i * 0.05, tagged(i));
  EXPECT_EQ(buffer.size(), 3u);
  EXPECT_EQ(buffer.takeDiscardedCount(), 2u);
  buffer.clear();
  EXPECT_EQ(buffer.size(), 0u);
  EXPECT_EQ(buffer.takeDiscardedCount(), 3u);
  EXPECT_TRUE(buffer.mayStillArrive(0.0));
}

}  // namespace
}  // namespace e2vins
