#include "mask_auc.h"

#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace e2vins {

void MaskAuc::add(const cv::Mat& dynamicity, const cv::Mat& mask) {
  if (dynamicity.type() != CV_32F || mask.type() != CV_8U || dynamicity.size() != mask.size())
    throw std::invalid_argument("MaskAuc: need CV_32F map and CV_8U mask of one size");
  for (int y = 0; y < mask.rows; ++y) {
    const float* d = dynamicity.ptr<float>(y);
    const uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      // Same rounding as cv::Mat::convertTo(CV_16U, 65535).
      const long level = std::lround(std::min(1.0f, std::max(0.0f, d[x])) * 65535.0f);
      (m[x] > 127 ? positive_ : negative_)[level]++;
    }
  }
}

uint64_t MaskAuc::positives() const { return std::accumulate(positive_.begin(), positive_.end(), uint64_t{0}); }
uint64_t MaskAuc::negatives() const { return std::accumulate(negative_.begin(), negative_.end(), uint64_t{0}); }

double MaskAuc::fractionAbove(double level, bool moving) const {
  const std::vector<uint64_t>& histogram = moving ? positive_ : negative_;
  const uint64_t total = std::accumulate(histogram.begin(), histogram.end(), uint64_t{0});
  if (total == 0) return std::numeric_limits<double>::quiet_NaN();
  const long first = std::lround(std::min(1.0, std::max(0.0, level)) * 65535.0) + 1;
  const uint64_t above = std::accumulate(histogram.begin() + std::min<long>(first, 65536), histogram.end(), uint64_t{0});
  return static_cast<double>(above) / static_cast<double>(total);
}

double MaskAuc::auc() const {
  const double p = static_cast<double>(positives()), n = static_cast<double>(negatives());
  if (p == 0 || n == 0) return std::numeric_limits<double>::quiet_NaN();
  double below = 0.0, u = 0.0;
  for (size_t i = 0; i < positive_.size(); ++i) {
    u += static_cast<double>(positive_[i]) * (below + 0.5 * static_cast<double>(negative_[i]));
    below += static_cast<double>(negative_[i]);
  }
  return u / (p * n);
}

}  // namespace e2vins
