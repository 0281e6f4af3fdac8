// Event chunks -> EventArray messages without the message packages: the
// codec's wire bytes are read into a morphed topic_tools::ShapeShifter,
// which can be published or written to a bag like any message.
#pragma once

#include <string>
#include <vector>

#include <ros/serialization.h>
#include <topic_tools/shape_shifter.h>

#include "e2vins/event_frontend/event_codec.h"
#include "e2vins/event_frontend/frames_to_events.h"

namespace e2vins {

// "dvs" -> dvs_msgs/EventArray, "dv_ros" -> dv_ros_msgs/EventArray.
inline bool parseEventMessageKind(const std::string& text, EventMessageKind* kind) {
  if (text == "dvs") {
    *kind = EventMessageKind::kDvs;
  } else if (text == "dv_ros") {
    *kind = EventMessageKind::kDvRos;
  } else {
    return false;
  }
  return true;
}

inline void morphToEventArray(EventMessageKind kind, topic_tools::ShapeShifter* shifter) {
  shifter->morph(kEventArrayMd5, eventArrayDataType(kind), eventArrayDefinition(kind), "");
}

// Fills an already morphed shifter with one packet; header stamp = chunk stamp.
inline void fillEventArray(const EventChunk& chunk, uint32_t seq, const std::string& frame_id, int width,
                           int height, topic_tools::ShapeShifter* shifter) {
  EventPacket packet;
  packet.seq = seq;
  packet.stamp = chunk.stamp;
  packet.frame_id = frame_id;
  packet.width = static_cast<uint32_t>(width);
  packet.height = static_cast<uint32_t>(height);
  packet.events = chunk.events;
  std::vector<uint8_t> bytes = encodeEventPacket(packet);
  ros::serialization::IStream stream(bytes.data(), static_cast<uint32_t>(bytes.size()));
  shifter->read(stream);
}

}  // namespace e2vins
