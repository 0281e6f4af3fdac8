// ROS-free codec for the event messages read from topics and bags:
// event_camera_msgs/EventPacket (event_camera_packet.h), and the ROS 1 wire
// format shared by dvs_msgs/EventArray, dv_ros_msgs/EventArray and
// prophesee_event_msgs/EventArray:
//   Header header (uint32 seq, time stamp, string frame_id)
//   uint32 height, uint32 width
//   Event[] events (uint16 x, uint16 y, time ts, bool polarity)  -> 13 bytes each
// Nodes hand the raw bytes of a topic_tools::ShapeShifter to decode, and wrap
// encoded bytes into a ShapeShifter to publish or write to a bag, so none of
// those message packages needs to be installed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "e2vins/common/types.h"
#include "e2vins/event_frontend/event_camera_packet.h"

namespace e2vins {

constexpr const char* kEventArrayMd5 = "5e8beee5a6c107e504c2e78903c224b8";

// The three EventArray types, then event_camera_msgs/EventPacket.
enum class EventMessageKind { kDvs, kDvRos, kProphesee, kEventCameraPacket };

// "dvs_msgs/EventArray", "dv_ros_msgs/EventArray", "prophesee_event_msgs/EventArray",
// "event_camera_msgs/EventPacket".
const char* eventArrayDataType(EventMessageKind kind);
const char* eventMessageMd5(EventMessageKind kind);
// Full message definition text (as in a bag's connection header) for the kind.
const std::string& eventArrayDefinition(EventMessageKind kind);
// Recognizes a data type + md5. Returns false (and fills *error with one line
// naming what is wrong) for any other type or a wrong md5.
bool recognizeEventArrayType(const std::string& datatype, const std::string& md5,
                             EventMessageKind* kind, std::string* error);

struct EventPacket {
  uint32_t seq = 0;
  double stamp = 0.0;  // header stamp, s
  std::string frame_id;
  uint32_t height = 0;
  uint32_t width = 0;
  std::vector<Event> events;
};

// Serializes a packet to the ROS 1 wire format.
std::vector<uint8_t> encodeEventPacket(const EventPacket& packet);

// Parses the wire format. Returns false with a one-line *error when the buffer
// is truncated or inconsistent; never reads out of bounds.
bool decodeEventPacket(const uint8_t* data, size_t size, EventPacket* packet, std::string* error);

// Decodes the messages of one event topic, of any recognized kind; keeps
// the EVT 3.0 stream state from one packet to the next (one per topic).
class EventMessageDecoder {
 public:
  // false with a one-line *error for a malformed message or an encoding
  // that carries no change events we can read.
  bool decode(EventMessageKind kind, const uint8_t* data, size_t size, EventPacket* packet, std::string* error);

 private:
  EventCameraPacket raw_;  // reused buffer
  Evt3Decoder evt3_;
};

}  // namespace e2vins
