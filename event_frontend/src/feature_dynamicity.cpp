#include "e2vins/event_frontend/feature_dynamicity.h"

#include <algorithm>
#include <cmath>

namespace e2vins {

double samplePatchMean(const cv::Mat& map, double u, double v, int radius) {
  if (map.empty() || map.type() != CV_32F || !std::isfinite(u) || !std::isfinite(v)) return 0.0;
  const int cx = static_cast<int>(std::lround(u)), cy = static_cast<int>(std::lround(v));
  const int x0 = std::max(0, cx - radius), x1 = std::min(map.cols - 1, cx + radius);
  const int y0 = std::max(0, cy - radius), y1 = std::min(map.rows - 1, cy + radius);
  if (x0 > x1 || y0 > y1) return 0.0;
  double sum = 0.0;
  for (int y = y0; y <= y1; ++y) {
    const float* row = map.ptr<float>(y);
    for (int x = x0; x <= x1; ++x) sum += row[x];
  }
  return sum / ((x1 - x0 + 1) * (y1 - y0 + 1));
}

FeatureDynamicityTracker::FeatureDynamicityTracker(double momentum, int patch_radius,
                                                   int event_camera)
    : momentum_(std::clamp(momentum, 0.0, 1.0)),
      patch_radius_(std::max(0, patch_radius)),
      event_camera_(event_camera) {}

void FeatureDynamicityTracker::update(const cv::Mat& dynamicity, FeatureFrame* frame) {
  std::unordered_map<int64_t, double> next;
  next.reserve(frame->features.size());
  const bool have_map = !dynamicity.empty();
  for (const FeatureObservation& f : frame->features) {
    if (f.camera != event_camera_ || next.count(f.id)) continue;
    const auto old = tracks_.find(f.id);
    if (!have_map) {
      if (old != tracks_.end()) next[f.id] = old->second;
      continue;
    }
    const double d_new = samplePatchMean(dynamicity, f.u, f.v, patch_radius_);
    next[f.id] = old == tracks_.end() ? d_new : momentum_ * old->second + (1.0 - momentum_) * d_new;
  }
  // A track seen only in another camera this frame is still alive.
  for (const FeatureObservation& f : frame->features) {
    if (next.count(f.id)) continue;
    const auto old = tracks_.find(f.id);
    if (old != tracks_.end()) next[f.id] = old->second;
  }
  tracks_.swap(next);
  for (FeatureObservation& f : frame->features) {
    const auto it = tracks_.find(f.id);
    f.dynamicity = it == tracks_.end() ? 0.0 : it->second;
  }
}

bool FeatureDynamicityTracker::value(int64_t id, double* d) const {
  const auto it = tracks_.find(id);
  if (it == tracks_.end()) return false;
  *d = it->second;
  return true;
}

}  // namespace e2vins
