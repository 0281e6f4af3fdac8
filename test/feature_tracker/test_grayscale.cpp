#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "e2vins/feature_tracker/grayscale.h"

namespace e2vins {
namespace {

// A BGR image with distinct channels so a swapped R/B order shows.
cv::Mat makeBgr() {
  cv::Mat bgr(4, 5, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(10 + 40 * x, 200 - 30 * y, 90);
  return bgr;
}

// Reference luma, ITU-R BT.601 weights.
uchar luma(const cv::Vec3b& bgr) {
  return cv::saturate_cast<uchar>(0.114 * bgr[0] + 0.587 * bgr[1] + 0.299 * bgr[2]);
}

void expectLuma(const cv::Mat& gray, const cv::Mat& bgr) {
  ASSERT_EQ(gray.type(), CV_8UC1);
  ASSERT_EQ(gray.size(), bgr.size());
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x)
      EXPECT_NEAR(gray.at<uchar>(y, x), luma(bgr.at<cv::Vec3b>(y, x)), 1) << x << "," << y;
}

TEST(Grayscale, Mono8IsPassedThrough) {
  cv::Mat mono(3, 3, CV_8UC1, cv::Scalar(77));
  cv::Mat gray = toGrayscale("mono8", mono);
  EXPECT_EQ(gray.data, mono.data);
  EXPECT_EQ(gray.at<uchar>(1, 1), 77);
}

TEST(Grayscale, Mono16KeepsTheHighByte) {
  cv::Mat mono(2, 2, CV_16UC1);
  mono.at<uint16_t>(0, 0) = 0;
  mono.at<uint16_t>(0, 1) = 65535;
  mono.at<uint16_t>(1, 0) = 256 * 100;
  mono.at<uint16_t>(1, 1) = 256 * 200 + 10;
  cv::Mat gray = toGrayscale("mono16", mono);
  ASSERT_EQ(gray.type(), CV_8UC1);
  EXPECT_EQ(gray.at<uchar>(0, 0), 0);
  EXPECT_EQ(gray.at<uchar>(0, 1), 255);
  EXPECT_EQ(gray.at<uchar>(1, 0), 100);
  EXPECT_EQ(gray.at<uchar>(1, 1), 200);
}

TEST(Grayscale, ColourEncodingsUseTheirChannelOrder) {
  const cv::Mat bgr = makeBgr();
  cv::Mat rgb, bgra, rgba;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  expectLuma(toGrayscale("bgr8", bgr), bgr);
  expectLuma(toGrayscale("rgb8", rgb), bgr);
  expectLuma(toGrayscale("bgra8", bgra), bgr);
  expectLuma(toGrayscale("rgba8", rgba), bgr);
  // The same bytes read as the wrong order give a different image.
  cv::Mat diff;
  cv::absdiff(toGrayscale("rgb8", bgr), toGrayscale("bgr8", bgr), diff);
  EXPECT_GT(cv::countNonZero(diff), 0);
}

TEST(Grayscale, UnsupportedEncodingIsNamed) {
  cv::Mat img(2, 2, CV_8UC3, cv::Scalar(0));
  try {
    toGrayscale("yuv422", img);
    FAIL() << "yuv422 accepted";
  } catch (const ImageEncodingError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("yuv422"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line";
  }
  EXPECT_FALSE(isSupportedEncoding("bayer_rggb8"));
  EXPECT_TRUE(isSupportedEncoding("bgr8"));
  EXPECT_THROW(toGrayscale("", img), ImageEncodingError);
}

TEST(Grayscale, DataContradictingTheEncodingIsRejected) {
  EXPECT_THROW(toGrayscale("bgr8", cv::Mat(2, 2, CV_8UC1)), ImageEncodingError);
  EXPECT_THROW(toGrayscale("mono8", cv::Mat(2, 2, CV_8UC3)), ImageEncodingError);
  EXPECT_THROW(toGrayscale("mono16", cv::Mat(2, 2, CV_8UC1)), ImageEncodingError);
  EXPECT_THROW(toGrayscale("mono8", cv::Mat()), ImageEncodingError);
}

}  // namespace
}  // namespace e2vins
