// Right (cam1) images waiting for the left (cam0) image of the same stamp.
// Both streams arrive in time order, each on its own; the left images are
// taken in order by whoever processes them (pipeline or tracker node).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

#include <opencv2/core.hpp>

namespace e2vins {

class StereoImageBuffer {
 public:
  // Stamps within `tolerance` (s) pair; at most `capacity` right images wait
  // (the oldest is discarded beyond that, e.g. when the left stream stopped).
  // A right image more than `jump_back` s before the newest one starts the
  // stream afresh (bag restarted or looped).
  explicit StereoImageBuffer(double tolerance = 1e-3, size_t capacity = 30, double jump_back = 1.0)
      : tolerance_(tolerance), capacity_(capacity), jump_back_(jump_back) {}

  // Stores a right image (not copied: pass one nobody else writes to).
  // Returns false, storing nothing, for a stamp that is not finite or not
  // after the newest one (and not a jump back either).
  bool addRight(double t, const cv::Mat& gray);

  // The right image paired with left_t, removed from the buffer; an empty
  // Mat when there is none yet. Right images older than left_t can pair
  // with no later left image and are discarded.
  cv::Mat takeFor(double left_t);

  // False once a right image newer than left_t has arrived: the one of
  // left_t, if any, would have come before it.
  bool mayStillArrive(double left_t) const { return !has_newest_ || newest_t_ <= left_t + tolerance_; }

  // Right images discarded unpaired since the last call.
  uint64_t takeDiscardedCount();

  // Forgets every waiting image (counted as discarded) and the newest stamp.
  void clear();

  size_t size() const { return waiting_.size(); }
  double tolerance() const { return tolerance_; }

 private:
  struct RightImage {
    double t;
    cv::Mat gray;
  };
  double tolerance_;
  size_t capacity_;
  double jump_back_;
  std::deque<RightImage> waiting_;
  bool has_newest_ = false;
  double newest_t_ = 0.0;
  uint64_t discarded_ = 0;
};

}  // namespace e2vins
