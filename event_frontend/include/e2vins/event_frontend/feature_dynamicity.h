// Per-feature dynamicity: D sampled at the feature (patch mean) and smoothed
// along the track with the momentum beta (event_momentum):
//   d <- beta d + (1 - beta) d_new, the first sample starting the track.
// Tracks missing from a frame have ended and are forgotten; an id that
// reappears starts afresh.
#pragma once

#include <cstdint>
#include <unordered_map>

#include <opencv2/core.hpp>

#include "e2vins/common/types.h"

namespace e2vins {

// Mean of a CV_32F map over the (2r+1)^2 patch around (u, v), clipped to the
// image; 0 when the patch lies entirely outside.
double samplePatchMean(const cv::Mat& map, double u, double v, int radius);

class FeatureDynamicityTracker {
 public:
  explicit FeatureDynamicityTracker(double momentum, int patch_radius = 2, int event_camera = 0);

  // Updates the tracks from the map (observations of event_camera only; other
  // cameras' observations of the same id get the same value) and writes the
  // smoothed value into each observation's dynamicity. An empty map (no
  // events for this frame) keeps every track's last value.
  void update(const cv::Mat& dynamicity, FeatureFrame* frame);

  // Smoothed value of a track; false if unknown.
  bool value(int64_t id, double* d) const;
  size_t size() const { return tracks_.size(); }
  void clear() { tracks_.clear(); }

 private:
  double momentum_;
  int patch_radius_;
  int event_camera_;
  std::unordered_map<int64_t, double> tracks_;
};

}  // namespace e2vins
