// Time-ordered store of incoming events. Sanitizes packets (events outside
// the sensor, timestamps going backwards inside or across packets, empty
// packets are counted and dropped) and hands out the events of a time window
// as one contiguous span.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "e2vins/common/types.h"

namespace e2vins {

struct EventStats {
  uint64_t packets = 0;          // packets offered, empty ones included
  uint64_t empty_packets = 0;
  uint64_t received = 0;         // events offered
  uint64_t accepted = 0;
  uint64_t out_of_sensor = 0;    // x >= width or y >= height
  uint64_t backwards_time = 0;   // earlier than the last accepted event
  uint64_t invalid_time = 0;     // NaN / infinite
  uint64_t time_resets = 0;      // large jump back in time (bag restarted): buffer cleared
  uint64_t dropped() const { return out_of_sensor + backwards_time + invalid_time; }
};

// A read-only view of consecutive events.
struct EventSpan {
  const Event* data = nullptr;
  size_t size = 0;
  const Event* begin() const { return data; }
  const Event* end() const { return data + size; }
  bool empty() const { return size == 0; }
};

class EventBuffer {
 public:
  // retention: events older than (newest - retention) are discarded.
  // reset_jump: a jump back in time larger than this clears the buffer
  // (e.g. a bag played again) instead of dropping everything that follows.
  EventBuffer(int width, int height, double retention = 2.0, double reset_jump = 1.0);

  void addPacket(const Event* events, size_t count);
  void addPacket(const std::vector<Event>& events) { addPacket(events.data(), events.size()); }

  // Events with t in (t_begin, t_end]. Valid until the next non-const call.
  EventSpan window(double t_begin, double t_end) const;

  // Forgets events with t <= t (no later frame will ask for them).
  void discardUpTo(double t);
  void clear();

  size_t size() const { return events_.size() - head_; }
  bool hasEvents() const { return size() > 0; }
  double newestTime() const { return newest_t_; }
  const EventStats& stats() const { return stats_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  void compact();

  int width_, height_;
  double retention_, reset_jump_;
  std::vector<Event> events_;
  size_t head_ = 0;  // index of the oldest kept event
  double newest_t_ = -1e300;
  bool any_accepted_ = false;
  EventStats stats_;
};

}  // namespace e2vins
