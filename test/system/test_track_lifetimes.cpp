// Track lifetimes counted from the ids of consecutive published frames.
#include <gtest/gtest.h>

#include "e2vins/system/track_lifetimes.h"

using e2vins::FeatureFrame;
using e2vins::TrackLifetimes;

namespace {
FeatureFrame frameWith(std::initializer_list<int64_t> ids) {
  FeatureFrame f;
  for (int64_t id : ids) {
    e2vins::FeatureObservation o;
    o.id = id;
    f.features.push_back(o);
    o.camera = 1;  // a cam1 observation of the same track counts once
    f.features.push_back(o);
  }
  return f;
}
}  // namespace

TEST(TrackLifetimes, CountsFramesPerTrackIncludingLiveOnes) {
  TrackLifetimes lives;
  EXPECT_EQ(lives.summary().tracks, 0u);
  // Track 1 lives 12 frames, 2 lives 1, 3 lives 3 (ended), 4 is alive for 2.
  for (int k = 0; k < 12; ++k) {
    if (k == 0) lives.addFrame(frameWith({1, 2, 3}));
    else if (k < 3) lives.addFrame(frameWith({1, 3}));
    else if (k < 10) lives.addFrame(frameWith({1}));
    else lives.addFrame(frameWith({1, 4}));
  }
  const e2vins::TrackLifeSummary s = lives.summary();
  EXPECT_EQ(s.tracks, 4u);                 // lives 1, 2, 3, 12
  EXPECT_DOUBLE_EQ(s.median_frames, 2.0);  // lower median of {1, 2, 3, 12}
  EXPECT_DOUBLE_EQ(s.p90_frames, 3.0);
  EXPECT_DOUBLE_EQ(s.share_at_least_10, 0.25);
}
