// The frame camera's exposure in the handheld profile: auto-exposure gain
// steps (the whole frame brightens or darkens within a few frames, as when
// the scene's light changes) and motion blur (each row integrates over the
// exposure time). Events see neither: a DVS pixel has no exposure.
#pragma once

#include <cstdint>
#include <vector>

#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace sim {

// The gain eases (cosine) from `from` to `to` over [t, t + ramp].
struct GainStep {
  double t = 0.0, ramp = 0.3, from = 1.0, to = 1.0;
};

struct Exposure {
  static constexpr int kMaxBlurSamples = 7;
  double time = 0.0;            // s the shutter stays open per row (0: no blur)
  std::vector<GainStep> steps;  // sorted, disjoint
  double gain(double t) const;  // 1 before the first step
  // Offsets from the row's time of the renders a frame averages for a blur
  // of `blur_px` pixels: one per 2 px of blur or less (an odd count, up to
  // kMaxBlurSamples, the middle one at 0), just 0 below 1 px.
  std::vector<double> sampleOffsets(double blur_px) const;
};

// How far (px) the image moves during `exposure` s: rotation plus
// translation seen at 4 m (the ground at the image edge is nearer, the
// facades farther), at focal length `focal` px.
double blurPixels(const BodyState& body, double exposure, double focal);

// Exposure 2-12 ms; a gain step every 3-8 s after the first 2 s, each to a
// gain of 0.6-1.5 (log-uniform) over 0.15-0.5 s.
Exposure drawExposure(uint64_t seed, double duration);

}  // namespace sim
}  // namespace e2vins
