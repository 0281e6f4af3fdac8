// Conversion of camera images in the ROS encodings we accept to the 8-bit
// grayscale the tracker works on. Pure function: no ROS types involved.
#pragma once

#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>

namespace e2vins {

// Thrown when the encoding is not one we read or does not match the Mat.
class ImageEncodingError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// True for mono8, mono16, bgr8, rgb8, bgra8, rgba8.
bool isSupportedEncoding(const std::string& encoding);

// Returns a CV_8UC1 image. mono8 is returned without a copy; mono16 keeps its
// 8 most significant bits. Throws ImageEncodingError (one line naming the
// encoding) for an unsupported encoding or a Mat whose type contradicts it.
cv::Mat toGrayscale(const std::string& encoding, const cv::Mat& image);

}  // namespace e2vins
