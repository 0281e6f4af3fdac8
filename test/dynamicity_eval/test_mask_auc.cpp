// ROC AUC and the calibration shares of the dynamicity scoring.
#include <gtest/gtest.h>

#include <cmath>

#include "mask_auc.h"

namespace e2vins {
namespace {

TEST(MaskAuc, SeparatedClassesScoreOneAndSharesCountAboveTheLevel) {
  // Left half moving with D = 0.9, right half static: a quarter at 0.7, the rest 0.1.
  cv::Mat d(4, 8, CV_32F, cv::Scalar(0.1f)), mask(4, 8, CV_8U, cv::Scalar(0));
  mask.colRange(0, 4).setTo(255);
  d.colRange(0, 4).setTo(0.9f);
  d(cv::Rect(4, 0, 4, 1)).setTo(0.7f);
  MaskAuc auc;
  auc.add(d, mask);
  EXPECT_EQ(auc.positives(), 16u);
  EXPECT_EQ(auc.negatives(), 16u);
  EXPECT_DOUBLE_EQ(auc.auc(), 1.0);
  EXPECT_DOUBLE_EQ(auc.fractionAbove(0.5, true), 1.0);
  EXPECT_DOUBLE_EQ(auc.fractionAbove(0.5, false), 0.25);
  EXPECT_DOUBLE_EQ(auc.fractionAbove(0.7, false), 0.0);  // strictly above
  EXPECT_DOUBLE_EQ(auc.fractionAbove(0.95, true), 0.0);
}

TEST(MaskAuc, TiesScoreOneHalfAndAnEmptyClassIsNaN) {
  cv::Mat d(2, 2, CV_32F, cv::Scalar(0.4f)), mask(2, 2, CV_8U, cv::Scalar(0));
  mask.at<uint8_t>(0, 0) = 255;
  MaskAuc auc;
  auc.add(d, mask);
  EXPECT_DOUBLE_EQ(auc.auc(), 0.5);
  MaskAuc static_only;
  static_only.add(d, cv::Mat(2, 2, CV_8U, cv::Scalar(0)));
  EXPECT_TRUE(std::isnan(static_only.auc()));
  EXPECT_TRUE(std::isnan(static_only.fractionAbove(0.5, true)));
  EXPECT_DOUBLE_EQ(static_only.fractionAbove(0.3, false), 1.0);
}

}  // namespace
}  // namespace e2vins
