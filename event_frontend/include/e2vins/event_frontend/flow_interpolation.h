// Intermediate frames between two camera frames along dense optical flow,
// for the frames-to-events converter: an edge then moves across the pixels
// between the frames as it did in the scene, so each pixel fires when the
// edge passes it (the event timing the dynamicity metric reads), instead of
// every pixel the edge sweeps fading at once as per-pixel linear
// interpolation has it (V2E's slow-motion idea with DIS flow, no network).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

namespace e2vins {

class FlowInterpolator {
 public:
  static constexpr int kMinFlowSide = 16;  // px; smaller frames get zero flow

  FlowInterpolator();

  // grey0/grey1: 8-bit single-channel frames (for the flow); log0/log1: their
  // log intensity (CV_32FC1), all of one size. Estimates the flow 0 -> 1
  // (zero where it cannot: frames under kMinFlowSide, a failed estimate).
  void setInterval(const cv::Mat& grey0, const cv::Mat& log0, const cv::Mat& grey1, const cv::Mat& log1);

  // Log intensity at fraction a in [0, 1] of the interval over the pixels
  // of `region` (a rectangle inside the frame; out gets its size): frame 0
  // warped forward by a of the flow blended with frame 1 warped back by 1 - a.
  void at(double a, const cv::Rect& region, cv::Mat* log_intensity) const;

  // Flow length (px over the whole interval) that `fraction` of the pixels
  // of `region` stay at or below; 0 before setInterval.
  double flowQuantile(double fraction, const cv::Rect& region) const;

  const cv::Mat& flow() const { return flow_; }  // CV_32FC2, 0 -> 1

 private:
  cv::Ptr<cv::DISOpticalFlow> dis_;
  cv::Mat padded0_, padded1_;  // log0/log1 with one replicated column and row more
  cv::Mat flow_;
};

}  // namespace e2vins
