#include "e2vins/feature_tracker/stereo_image_buffer.h"

#include <cmath>

namespace e2vins {

bool StereoImageBuffer::addRight(double t, const cv::Mat& gray) {
  if (!std::isfinite(t)) return false;
  if (has_newest_ && newest_t_ - t > jump_back_) clear();
  if (has_newest_ && t <= newest_t_) return false;
  has_newest_ = true;
  newest_t_ = t;
  waiting_.push_back({t, gray});
  while (waiting_.size() > capacity_) {
    waiting_.pop_front();
    ++discarded_;
  }
  return true;
}

cv::Mat StereoImageBuffer::takeFor(double left_t) {
  while (!waiting_.empty() && waiting_.front().t < left_t - tolerance_) {
    waiting_.pop_front();
    ++discarded_;
  }
  if (waiting_.empty() || std::abs(waiting_.front().t - left_t) > tolerance_) return cv::Mat();
  cv::Mat gray = waiting_.front().gray;
  waiting_.pop_front();
  return gray;
}

uint64_t StereoImageBuffer::takeDiscardedCount() {
  const uint64_t count = discarded_;
  discarded_ = 0;
  return count;
}

void StereoImageBuffer::clear() {
  discarded_ += waiting_.size();
  waiting_.clear();
  has_newest_ = false;
}

}  // namespace e2vins
