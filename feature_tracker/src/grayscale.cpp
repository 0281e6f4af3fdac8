#include "e2vins/feature_tracker/grayscale.h"

#include <opencv2/imgproc.hpp>

namespace e2vins {
namespace {

struct EncodingInfo {
  const char* name;
  int mat_type;     // what a Mat in this encoding must be
  int cvt_code;     // -1: no colour conversion
};

const EncodingInfo kEncodings[] = {
    {"mono8", CV_8UC1, -1},
    {"mono16", CV_16UC1, -1},
    {"bgr8", CV_8UC3, cv::COLOR_BGR2GRAY},
    {"rgb8", CV_8UC3, cv::COLOR_RGB2GRAY},
    {"bgra8", CV_8UC4, cv::COLOR_BGRA2GRAY},
    {"rgba8", CV_8UC4, cv::COLOR_RGBA2GRAY},
};

const EncodingInfo* findEncoding(const std::string& encoding) {
  for (const EncodingInfo& info : kEncodings) {
    if (encoding == info.name) return &info;
  }
  return nullptr;
}

}  // namespace

bool isSupportedEncoding(const std::string& encoding) { return findEncoding(encoding) != nullptr; }

cv::Mat toGrayscale(const std::string& encoding, const cv::Mat& image) {
  const EncodingInfo* info = findEncoding(encoding);
  if (info == nullptr) {
    throw ImageEncodingError("unsupported image encoding '" + encoding +
                             "' (expected mono8, mono16, bgr8, rgb8, bgra8 or rgba8)");
  }
  if (image.empty()) throw ImageEncodingError("empty " + encoding + " image");
  if (image.type() != info->mat_type) {
    throw ImageEncodingError("image data (" + std::to_string(image.channels()) + " channels, depth " +
                             std::to_string(image.depth()) + ") does not match encoding '" +
                             encoding + "'");
  }
  if (info->mat_type == CV_8UC1) return image;
  cv::Mat gray;
  if (info->mat_type == CV_16UC1) {
    image.convertTo(gray, CV_8U, 1.0 / 256.0);
  } else {
    cv::cvtColor(image, gray, info->cvt_code);
  }
  return gray;
}

}  // namespace e2vins
