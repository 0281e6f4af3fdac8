#include "e2vins/system/weights_image.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace e2vins {

cv::Scalar weightColour(double weight) {
  const double w = std::clamp(weight, 0.0, 1.0);
  // Red -> yellow over [0, 0.5], yellow -> green over [0.5, 1].
  const double red = w < 0.5 ? 255.0 : 255.0 * (1.0 - w) * 2.0;
  const double green = w < 0.5 ? 255.0 * w * 2.0 : 255.0;
  return cv::Scalar(0, green, red);
}

cv::Mat drawFeatureWeights(const cv::Mat& gray, const std::vector<FeatureWeightRecord>& weights) {
  cv::Mat canvas;
  cv::cvtColor(gray, canvas, cv::COLOR_GRAY2BGR);
  for (const FeatureWeightRecord& record : weights)
    cv::circle(canvas, cv::Point2d(record.u, record.v), 3, weightColour(record.weight), cv::FILLED, cv::LINE_AA);
  return canvas;
}

}  // namespace e2vins
