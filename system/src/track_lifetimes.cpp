#include "e2vins/system/track_lifetimes.h"

#include <algorithm>

namespace e2vins {

void TrackLifetimes::addFrame(const FeatureFrame& frame) {
  std::unordered_map<int64_t, int> next;
  next.reserve(frame.features.size());
  for (const FeatureObservation& f : frame.features) {
    const auto it = alive_.find(f.id);
    next[f.id] = it == alive_.end() ? 1 : it->second + 1;
  }
  for (const auto& kv : alive_)
    if (!next.count(kv.first)) ended_.push_back(kv.second);
  alive_.swap(next);
}

TrackLifeSummary TrackLifetimes::summary() const {
  std::vector<int> lives = ended_;
  for (const auto& kv : alive_) lives.push_back(kv.second);
  TrackLifeSummary s;
  s.tracks = lives.size();
  if (lives.empty()) return s;
  std::sort(lives.begin(), lives.end());
  const auto at = [&](double q) { return static_cast<double>(lives[static_cast<size_t>(q * (lives.size() - 1))]); };
  s.median_frames = at(0.5);
  s.p90_frames = at(0.9);
  s.share_at_least_10 =
      static_cast<double>(lives.end() - std::lower_bound(lives.begin(), lives.end(), 10)) / lives.size();
  return s;
}

}  // namespace e2vins
