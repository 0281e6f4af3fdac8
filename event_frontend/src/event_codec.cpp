#include "e2vins/event_frontend/event_codec.h"

#include <cmath>
#include <cstring>

#include "ros_wire.h"

namespace e2vins {
namespace {

constexpr size_t kEventWireSize = 13;  // uint16 x, uint16 y, uint32 sec, uint32 nsec, uint8 polarity

std::string definitionFor(const std::string& package) {
  return "Header header\n"
         "uint32 height\n"
         "uint32 width\n"
         "Event[] events\n"
         "\n"
         "================================================================================\n"
         "MSG: std_msgs/Header\n"
         "uint32 seq\n"
         "time stamp\n"
         "string frame_id\n"
         "\n"
         "================================================================================\n"
         "MSG: " + package + "/Event\n"
         "uint16 x\n"
         "uint16 y\n"
         "time ts\n"
         "bool polarity\n";
}

const char* packageOf(EventMessageKind kind) {
  switch (kind) {
    case EventMessageKind::kDvs: return "dvs_msgs";
    case EventMessageKind::kDvRos: return "dv_ros_msgs";
    case EventMessageKind::kProphesee: return "prophesee_event_msgs";
    case EventMessageKind::kEventCameraPacket: return "event_camera_msgs";
  }
  return "dvs_msgs";
}

const std::string kEventCameraPacketDefinition =
    "Header header\n"
    "uint32 height\n"
    "uint32 width\n"
    "uint64 seq\n"
    "uint64 time_base\n"
    "string encoding\n"
    "bool is_bigendian\n"
    "uint8[] events\n"
    "\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "uint32 seq\n"
    "time stamp\n"
    "string frame_id\n";

constexpr EventMessageKind kAllKinds[] = {EventMessageKind::kDvs, EventMessageKind::kDvRos,
                                          EventMessageKind::kProphesee, EventMessageKind::kEventCameraPacket};

}  // namespace

const char* eventArrayDataType(EventMessageKind kind) {
  switch (kind) {
    case EventMessageKind::kDvs: return "dvs_msgs/EventArray";
    case EventMessageKind::kDvRos: return "dv_ros_msgs/EventArray";
    case EventMessageKind::kProphesee: return "prophesee_event_msgs/EventArray";
    case EventMessageKind::kEventCameraPacket: return kEventCameraPacketType;
  }
  return "dvs_msgs/EventArray";
}

const char* eventMessageMd5(EventMessageKind kind) {
  return kind == EventMessageKind::kEventCameraPacket ? kEventCameraPacketMd5 : kEventArrayMd5;
}

const std::string& eventArrayDefinition(EventMessageKind kind) {
  static const std::string dvs = definitionFor(packageOf(EventMessageKind::kDvs));
  static const std::string dv_ros = definitionFor(packageOf(EventMessageKind::kDvRos));
  static const std::string prophesee = definitionFor(packageOf(EventMessageKind::kProphesee));
  switch (kind) {
    case EventMessageKind::kDvRos: return dv_ros;
    case EventMessageKind::kProphesee: return prophesee;
    case EventMessageKind::kEventCameraPacket: return kEventCameraPacketDefinition;
    case EventMessageKind::kDvs: break;
  }
  return dvs;
}

bool recognizeEventArrayType(const std::string& datatype, const std::string& md5, EventMessageKind* kind,
                             std::string* error) {
  for (EventMessageKind candidate : kAllKinds) {
    if (datatype != eventArrayDataType(candidate)) continue;
    const std::string expected = eventMessageMd5(candidate);
    if (md5 != expected && md5 != "*") {
      *error = "event topic type " + datatype + " has md5sum " + md5 + ", expected " + expected;
      return false;
    }
    *kind = candidate;
    return true;
  }
  *error = "unsupported event message type '" + datatype +
           "' (expected dvs_msgs/EventArray, dv_ros_msgs/EventArray, prophesee_event_msgs/EventArray or "
           "event_camera_msgs/EventPacket)";
  return false;
}

std::vector<uint8_t> encodeEventPacket(const EventPacket& packet) {
  std::vector<uint8_t> out;
  out.reserve(4 + 8 + 4 + packet.frame_id.size() + 12 + packet.events.size() * kEventWireSize);
  wire::Writer w(&out);
  w.put<uint32_t>(packet.seq);
  w.putTime(packet.stamp);
  w.putBytes(packet.frame_id.data(), packet.frame_id.size());
  w.put<uint32_t>(packet.height);
  w.put<uint32_t>(packet.width);
  w.put<uint32_t>(static_cast<uint32_t>(packet.events.size()));
  for (const Event& e : packet.events) {
    w.put<uint16_t>(e.x);
    w.put<uint16_t>(e.y);
    w.putTime(e.t);
    w.put<uint8_t>(e.polarity ? 1 : 0);
  }
  return out;
}

bool decodeEventPacket(const uint8_t* data, size_t size, EventPacket* packet, std::string* error) {
  wire::Reader r(data, size);
  uint32_t frame_id_length = 0, count = 0;
  if (!r.get(&packet->seq) || !r.getTime(&packet->stamp) || !r.get(&frame_id_length)) {
    *error = "event packet truncated in its header (" + std::to_string(size) + " bytes)";
    return false;
  }
  if (!r.getBytes(frame_id_length, &packet->frame_id)) {
    *error = "event packet frame_id length " + std::to_string(frame_id_length) + " exceeds the message";
    return false;
  }
  if (!r.get(&packet->height) || !r.get(&packet->width) || !r.get(&count)) {
    *error = "event packet truncated before its event array";
    return false;
  }
  if (r.remaining() / kEventWireSize < count || r.remaining() != static_cast<size_t>(count) * kEventWireSize) {
    *error = "event packet declares " + std::to_string(count) + " events but carries " +
             std::to_string(r.remaining()) + " bytes for them";
    return false;
  }
  packet->events.resize(count);
  const uint8_t* p = r.cursor();
  for (uint32_t i = 0; i < count; ++i, p += kEventWireSize) {
    Event& e = packet->events[i];
    uint32_t sec, nsec;
    std::memcpy(&e.x, p, 2);
    std::memcpy(&e.y, p + 2, 2);
    std::memcpy(&sec, p + 4, 4);
    std::memcpy(&nsec, p + 8, 4);
    e.t = sec + nsec * 1e-9;
    e.polarity = p[12] != 0;
  }
  return true;
}

bool EventMessageDecoder::decode(EventMessageKind kind, const uint8_t* data, size_t size, EventPacket* packet,
                                 std::string* error) {
  if (kind != EventMessageKind::kEventCameraPacket) return decodeEventPacket(data, size, packet, error);
  if (!parseEventCameraPacket(data, size, &raw_, error)) return false;
  packet->seq = raw_.header_seq;
  packet->stamp = raw_.stamp;
  packet->frame_id = raw_.frame_id;
  packet->height = raw_.height;
  packet->width = raw_.width;
  packet->events.clear();
  if (raw_.encoding == "evt3") {
    evt3_.decode(raw_.events.data(), raw_.events.size(), raw_.is_bigendian, raw_.stamp, &packet->events);
    return true;
  }
  if (raw_.encoding == "mono") return decodeMonoEvents(raw_, &packet->events, error);
  *error = "event packet encoding '" + raw_.encoding + "' is not supported (evt3 or mono; trigger packets carry no "
           "change events)";
  return false;
}

}  // namespace e2vins
