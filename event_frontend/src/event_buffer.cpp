#include "e2vins/event_frontend/event_buffer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace e2vins {

EventBuffer::EventBuffer(int width, int height, double retention, double reset_jump)
    : width_(width), height_(height), retention_(retention), reset_jump_(reset_jump) {}

void EventBuffer::addPacket(const Event* events, size_t count) {
  ++stats_.packets;
  if (count == 0) {
    ++stats_.empty_packets;
    return;
  }
  stats_.received += count;
  // A packet that starts far before what we have means the source restarted:
  // start over rather than dropping everything that follows as "backwards".
  if (any_accepted_ && std::isfinite(events[0].t) && events[0].t < newest_t_ - reset_jump_) {
    ++stats_.time_resets;
    clear();
  }
  // The usual packet is valid and in order throughout: its leading run of
  // such events is appended in one go, the rest is sorted out one by one.
  size_t in_order = 0;
  double last_t = any_accepted_ ? newest_t_ : -std::numeric_limits<double>::infinity();
  while (in_order < count) {
    const Event& e = events[in_order];
    if (!std::isfinite(e.t) || e.x >= width_ || e.y >= height_ || e.t < last_t) break;
    last_t = e.t;
    ++in_order;
  }
  if (in_order > 0) {
    events_.insert(events_.end(), events, events + in_order);
    newest_t_ = last_t;
    any_accepted_ = true;
    stats_.accepted += in_order;
  }
  for (size_t i = in_order; i < count; ++i) {
    const Event& e = events[i];
    if (!std::isfinite(e.t)) {
      ++stats_.invalid_time;
    } else if (e.x >= width_ || e.y >= height_) {
      ++stats_.out_of_sensor;
    } else if (any_accepted_ && e.t < newest_t_) {
      ++stats_.backwards_time;
    } else {
      events_.push_back(e);
      newest_t_ = e.t;
      any_accepted_ = true;
      ++stats_.accepted;
    }
  }
  discardUpTo(newest_t_ - retention_);
}

EventSpan EventBuffer::window(double t_begin, double t_end) const {
  const auto first = events_.begin() + static_cast<std::ptrdiff_t>(head_);
  const auto lo = std::upper_bound(first, events_.end(), t_begin,
                                   [](double t, const Event& e) { return t < e.t; });
  const auto hi = std::upper_bound(lo, events_.end(), t_end,
                                   [](double t, const Event& e) { return t < e.t; });
  EventSpan span;
  span.data = events_.data() + (lo - events_.begin());
  span.size = static_cast<size_t>(hi - lo);
  return span;
}

void EventBuffer::discardUpTo(double t) {
  const auto first = events_.begin() + static_cast<std::ptrdiff_t>(head_);
  const auto it = std::upper_bound(first, events_.end(), t,
                                   [](double tt, const Event& e) { return tt < e.t; });
  head_ = static_cast<size_t>(it - events_.begin());
  compact();
}

void EventBuffer::clear() {
  events_.clear();
  head_ = 0;
  any_accepted_ = false;
  newest_t_ = -1e300;
}

// Moves the kept events to the front once the discarded prefix dominates, so
// the storage stays contiguous at amortized O(1) per event.
void EventBuffer::compact() {
  if (head_ == events_.size()) {
    events_.clear();
    head_ = 0;
  } else if (head_ > 4096 && head_ * 2 > events_.size()) {
    events_.erase(events_.begin(), events_.begin() + static_cast<std::ptrdiff_t>(head_));
    head_ = 0;
  }
}

}  // namespace e2vins
