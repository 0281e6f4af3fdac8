// Shi-Tomasi corners (minimum eigenvalue of the 3x3 structure tensor, as
// cv::goodFeaturesToTrack with its defaults) scored only on the image tiles
// the mask leaves open, with buffers kept between calls. With a tracker
// topping up a few features per frame, most of the image is masked, and
// goodFeaturesToTrack would score all of it and allocate megabytes each call.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace e2vins {

class CornerDetector {
 public:
  // Up to max_corners corners where mask (CV_8UC1, same size as gray) is
  // non-zero, strongest first, pairwise at least min_distance apart, none
  // weaker than quality * the strongest response under the mask; local
  // maxima of the response only, never on the outermost pixel ring.
  void detect(const cv::Mat& gray, const cv::Mat& mask, int max_corners, double quality,
              double min_distance, std::vector<cv::Point2f>* corners);

 private:
  struct Candidate {
    float response;
    int x, y;
  };
  cv::Mat response_;      // CV_32F: the score on scored tiles, 0 elsewhere
  cv::Mat tile_response_; // scratch for one tile plus its margin
  std::vector<cv::Rect> tiles_;  // tiles scored in this call
  std::vector<Candidate> candidates_;
  std::vector<std::vector<cv::Point2f>> grid_;  // accepted corners by min_distance cell
};

}  // namespace e2vins
