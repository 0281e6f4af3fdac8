#include "e2vins/feature_tracker/publish_gate.h"

namespace e2vins {

bool PublishGate::admit(double t) {
  if (rate_hz_ <= 0.0) return true;
  const double period = 1.0 / rate_hz_;
  // Frames are due on a fixed schedule anchored at the first published one,
  // so jitter and camera rates that are not a multiple of the target rate
  // average out. A tenth of a period of slack keeps a frame that arrives a
  // hair early from being skipped.
  const bool fresh_anchor = !started_ || t < anchor_t_ ||
                            t - (anchor_t_ + published_ * period) > period;  // gap: re-anchor
  if (fresh_anchor) {
    started_ = true;
    anchor_t_ = t;
    published_ = 1;
    return true;
  }
  if (t - anchor_t_ >= (published_ - 0.1) * period) {
    ++published_;
    return true;
  }
  return false;
}

}  // namespace e2vins
