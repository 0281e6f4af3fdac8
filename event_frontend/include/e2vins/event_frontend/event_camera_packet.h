// event_camera_msgs/EventPacket, the message of the current ROS event-camera
// drivers (metavision_driver, libcaer_driver): the events stay in the
// sensor's compact encoding inside a byte array.
//   Header header, uint32 height, uint32 width, uint64 seq, uint64 time_base,
//   string encoding, bool is_bigendian, uint8[] events
// Encodings decoded here: "evt3" (Prophesee EVT 3.0, 16-bit words, sensor
// time in microseconds mapped to the header stamps, see Evt3Decoder) and
// "mono" (64-bit words: bit 63 polarity, bits 48-62 y, 32-47 x, 0-31 the
// time in ns since the header stamp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "e2vins/common/types.h"

namespace e2vins {

constexpr const char* kEventCameraPacketType = "event_camera_msgs/EventPacket";
constexpr const char* kEventCameraPacketMd5 = "8a6101b351a64529ac77bd8b71074e52";

struct EventCameraPacket {
  uint32_t header_seq = 0;
  double stamp = 0.0;  // header stamp, s
  std::string frame_id;
  uint32_t height = 0;
  uint32_t width = 0;
  uint64_t seq = 0;
  uint64_t time_base = 0;
  std::string encoding;
  bool is_bigendian = false;
  std::vector<uint8_t> events;
};

// The ROS 1 wire format, both ways. parse returns false with a one-line
// *error when the buffer is truncated or inconsistent; it never reads out of
// bounds.
std::vector<uint8_t> serializeEventCameraPacket(const EventCameraPacket& packet);
bool parseEventCameraPacket(const uint8_t* data, size_t size, EventCameraPacket* packet, std::string* error);

// EVT 3.0 stream state. A stream is cut into packets anywhere, so the
// decoder keeps the time, row, polarity and vector base across packets; one
// decoder per topic.
class Evt3Decoder {
 public:
  // Appends the change events of one packet's words to *events, at
  // t = sensor time + offset. The offset starts at the first packet's stamp
  // less its first event's sensor time and then follows the stamps slowly
  // (a driver stamps packets with the host's arrival time, which jitters by
  // milliseconds; the two clocks drift by tens of ppm), never so fast that
  // a time goes back. Events before the stream's first complete time (high
  // and low words) are skipped: their time is unknown. Returns the number
  // appended.
  size_t decode(const uint8_t* bytes, size_t size, bool big_endian, double stamp, std::vector<Event>* events);

  // Sensor time in microseconds, rollovers of the 24-bit counter included.
  uint64_t sensorTimeUs() const { return epoch_ + (time_high_ << 12) + time_low_; }

 private:
  void setTimeHigh(uint64_t high);
  void emit(uint16_t x, bool polarity, double stamp, std::vector<Event>* events);

  uint64_t epoch_ = 0;       // multiples of 2^24 us added by rollovers
  uint64_t time_high_ = 0;   // 12 bits
  uint64_t time_low_ = 0;    // 12 bits
  bool have_high_ = false, have_time_ = false;
  uint16_t y_ = 0;
  uint16_t base_x_ = 0;
  bool vector_polarity_ = false;
  bool packet_started_ = false;  // an event of this packet was emitted
  bool have_offset_ = false;
  double offset_ = 0.0;   // host time - sensor time, s
  double last_t_ = 0.0;   // newest time emitted
};

// Decodes the "mono" encoding; false with *error on a size that is not a
// whole number of 64-bit words.
bool decodeMonoEvents(const EventCameraPacket& packet, std::vector<Event>* events, std::string* error);

}  // namespace e2vins
