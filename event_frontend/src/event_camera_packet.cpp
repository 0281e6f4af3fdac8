#include "e2vins/event_frontend/event_camera_packet.h"

#include <algorithm>

#include "ros_wire.h"

namespace e2vins {
namespace {

// EVT 3.0 word types (the top 4 bits of each 16-bit word).
enum Evt3Type : uint8_t {
  kAddrY = 0x0,      // row (bits 0-10)
  kAddrX = 0x2,      // one event: column (bits 0-10), polarity (bit 11)
  kVectBaseX = 0x3,  // column and polarity of the vector events that follow
  kVect12 = 0x4,     // 12 columns from the base, a bit each
  kVect8 = 0x5,      // 8 columns from the base
  kTimeLow = 0x6,    // low 12 bits of the 24-bit microsecond counter
  kTimeHigh = 0x8,   // high 12 bits
};
// A new high time this far below the last one is the counter wrapping
// (16.8 s period); a smaller step back is reordering, not a wrap.
constexpr uint64_t kRolloverStep = 2048;
// Share of a packet's stamp error taken into the clock offset: jitter of a
// few ms averages out over about a hundred packets (a second or so).
constexpr double kOffsetGain = 0.01;

uint16_t readWord(const uint8_t* p, bool big_endian) {
  return big_endian ? static_cast<uint16_t>((p[0] << 8) | p[1]) : static_cast<uint16_t>(p[0] | (p[1] << 8));
}

uint64_t readWord64(const uint8_t* p, bool big_endian) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[big_endian ? 7 - i : i]) << (8 * i);
  return v;
}

}  // namespace

std::vector<uint8_t> serializeEventCameraPacket(const EventCameraPacket& packet) {
  std::vector<uint8_t> out;
  out.reserve(64 + packet.frame_id.size() + packet.encoding.size() + packet.events.size());
  wire::Writer w(&out);
  w.put<uint32_t>(packet.header_seq);
  w.putTime(packet.stamp);
  w.putBytes(packet.frame_id.data(), packet.frame_id.size());
  w.put<uint32_t>(packet.height);
  w.put<uint32_t>(packet.width);
  w.put<uint64_t>(packet.seq);
  w.put<uint64_t>(packet.time_base);
  w.putBytes(packet.encoding.data(), packet.encoding.size());
  w.put<uint8_t>(packet.is_bigendian ? 1 : 0);
  w.putBytes(packet.events.data(), packet.events.size());
  return out;
}

bool parseEventCameraPacket(const uint8_t* data, size_t size, EventCameraPacket* packet, std::string* error) {
  wire::Reader r(data, size);
  uint8_t big_endian = 0;
  if (!r.get(&packet->header_seq) || !r.getTime(&packet->stamp) || !r.getString(&packet->frame_id)) {
    *error = "event packet truncated in its header (" + std::to_string(size) + " bytes)";
    return false;
  }
  if (!r.get(&packet->height) || !r.get(&packet->width) || !r.get(&packet->seq) || !r.get(&packet->time_base) ||
      !r.getString(&packet->encoding) || !r.get(&big_endian)) {
    *error = "event packet truncated before its encoding ended (" + std::to_string(size) + " bytes)";
    return false;
  }
  packet->is_bigendian = big_endian != 0;
  if (!r.getByteArray(&packet->events)) {
    *error = "event packet's event bytes exceed the message (" + std::to_string(size) + " bytes)";
    return false;
  }
  if (r.remaining() != 0) {
    *error = "event packet has " + std::to_string(r.remaining()) + " bytes after its event array";
    return false;
  }
  return true;
}

void Evt3Decoder::setTimeHigh(uint64_t high) {
  if (have_high_ && high + kRolloverStep < time_high_) epoch_ += uint64_t{1} << 24;
  time_high_ = high;
  have_high_ = true;
}

void Evt3Decoder::emit(uint16_t x, bool polarity, double stamp, std::vector<Event>* events) {
  if (!have_time_) return;
  const double sensor_t = static_cast<double>(sensorTimeUs()) * 1e-6;
  if (!packet_started_) {
    packet_started_ = true;
    const double measured = stamp - sensor_t;
    if (!have_offset_) {
      offset_ = measured;
      have_offset_ = true;
    } else {
      offset_ += kOffsetGain * (measured - offset_);
      // The offset may shrink only by the gap to the previous packet's end.
      if (sensor_t + offset_ < last_t_) offset_ = last_t_ - sensor_t;
    }
  }
  Event e;
  e.t = std::max(sensor_t + offset_, last_t_);
  e.x = x;
  e.y = y_;
  e.polarity = polarity;
  last_t_ = e.t;
  events->push_back(e);
}

size_t Evt3Decoder::decode(const uint8_t* bytes, size_t size, bool big_endian, double stamp,
                           std::vector<Event>* events) {
  const size_t before = events->size();
  packet_started_ = false;
  for (size_t i = 0; i + 1 < size; i += 2) {
    const uint16_t word = readWord(bytes + i, big_endian);
    const uint16_t payload = word & 0x0FFF;
    switch (word >> 12) {
      case kAddrY:
        y_ = payload & 0x07FF;
        break;
      case kAddrX:
        emit(payload & 0x07FF, (payload >> 11) != 0, stamp, events);
        break;
      case kVectBaseX:
        base_x_ = payload & 0x07FF;
        vector_polarity_ = (payload >> 11) != 0;
        break;
      case kVect12:
      case kVect8: {
        const int n = (word >> 12) == kVect12 ? 12 : 8;
        for (int k = 0; k < n; ++k) {
          if (payload & (1u << k)) emit(static_cast<uint16_t>(base_x_ + k), vector_polarity_, stamp, events);
        }
        base_x_ = static_cast<uint16_t>(base_x_ + n);
        break;
      }
      case kTimeLow:
        time_low_ = payload;
        have_time_ = have_high_;
        break;
      case kTimeHigh:
        setTimeHigh(payload);
        break;
      default:  // triggers, extensions, padding: no change events
        break;
    }
  }
  return events->size() - before;
}

bool decodeMonoEvents(const EventCameraPacket& packet, std::vector<Event>* events, std::string* error) {
  if (packet.events.size() % 8 != 0) {
    *error = "mono event packet of " + std::to_string(packet.events.size()) +
             " bytes is not a whole number of 8-byte events";
    return false;
  }
  const size_t n = packet.events.size() / 8;
  events->reserve(events->size() + n);
  for (size_t i = 0; i < n; ++i) {
    const uint64_t v = readWord64(packet.events.data() + 8 * i, packet.is_bigendian);
    Event e;
    e.polarity = (v >> 63) != 0;
    e.y = static_cast<uint16_t>((v >> 48) & 0x7FFF);
    e.x = static_cast<uint16_t>((v >> 32) & 0xFFFF);
    e.t = packet.stamp + static_cast<double>(v & 0xFFFFFFFFu) * 1e-9;
    events->push_back(e);
  }
  return true;
}

}  // namespace e2vins
