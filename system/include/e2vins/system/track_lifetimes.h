// How many published frames each feature track lives: initialization and
// the window need tracks that span it, and the tracker's ids say how long
// they do (summary.json: track_life_*).
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "e2vins/common/types.h"

namespace e2vins {

struct TrackLifeSummary {
  uint64_t tracks = 0;
  double median_frames = 0.0;
  double p90_frames = 0.0;
  double share_at_least_10 = 0.0;  // of the tracks, those seen in >= 10 published frames
};

class TrackLifetimes {
 public:
  void addFrame(const FeatureFrame& frame);
  // Ended tracks and the ones still alive.
  TrackLifeSummary summary() const;

 private:
  std::unordered_map<int64_t, int> alive_;  // id -> frames seen
  std::vector<int> ended_;
};

}  // namespace e2vins
