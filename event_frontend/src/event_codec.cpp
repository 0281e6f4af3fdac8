#include "e2vins/event_frontend/event_codec.h"

#include <cmath>
#include <cstring>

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
  }
  return "dvs_msgs";
}

class Writer {
 public:
  explicit Writer(std::vector<uint8_t>* out) : out_(out) {}
  template <typename T>
  void put(T value) {
    const size_t at = out_->size();
    out_->resize(at + sizeof(T));
    std::memcpy(out_->data() + at, &value, sizeof(T));  // ROS 1 wire format is little-endian
  }
  void putTime(double t) {
    // ROS time is unsigned 32-bit seconds: clamp, since casting anything
    // outside that range (or NaN) is undefined behaviour.
    if (!(t >= 0.0)) t = 0.0;
    if (t > 4294967295.0) t = 4294967295.0;
    const double sec = std::floor(t);
    uint32_t nsec = static_cast<uint32_t>(std::llround((t - sec) * 1e9));
    uint32_t whole = static_cast<uint32_t>(sec);
    if (nsec >= 1000000000u) {
      nsec -= 1000000000u;
      ++whole;
    }
    put<uint32_t>(whole);
    put<uint32_t>(nsec);
  }

 private:
  std::vector<uint8_t>* out_;
};

class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  size_t remaining() const { return size_ - offset_; }
  template <typename T>
  bool get(T* value) {
    if (remaining() < sizeof(T)) return false;
    std::memcpy(value, data_ + offset_, sizeof(T));
    offset_ += sizeof(T);
    return true;
  }
  bool getTime(double* t) {
    uint32_t sec = 0, nsec = 0;
    if (!get(&sec) || !get(&nsec)) return false;
    *t = sec + nsec * 1e-9;
    return true;
  }
  bool getBytes(size_t n, std::string* out) {
    if (remaining() < n) return false;
    out->assign(reinterpret_cast<const char*>(data_ + offset_), n);
    offset_ += n;
    return true;
  }
  const uint8_t* cursor() const { return data_ + offset_; }
  void skip(size_t n) { offset_ += n; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t offset_ = 0;
};

}  // namespace

const char* eventArrayDataType(EventMessageKind kind) {
  switch (kind) {
    case EventMessageKind::kDvs: return "dvs_msgs/EventArray";
    case EventMessageKind::kDvRos: return "dv_ros_msgs/EventArray";
    case EventMessageKind::kProphesee: return "prophesee_event_msgs/EventArray";
  }
  return "dvs_msgs/EventArray";
}

const std::string& eventArrayDefinition(EventMessageKind kind) {
  static const std::string dvs = definitionFor(packageOf(EventMessageKind::kDvs));
  static const std::string dv_ros = definitionFor(packageOf(EventMessageKind::kDvRos));
  static const std::string prophesee = definitionFor(packageOf(EventMessageKind::kProphesee));
  switch (kind) {
    case EventMessageKind::kDvRos: return dv_ros;
    case EventMessageKind::kProphesee: return prophesee;
    default: return dvs;
  }
}

bool recognizeEventArrayType(const std::string& datatype, const std::string& md5, EventMessageKind* kind,
                             std::string* error) {
  for (EventMessageKind candidate :
       {EventMessageKind::kDvs, EventMessageKind::kDvRos, EventMessageKind::kProphesee}) {
    if (datatype != eventArrayDataType(candidate)) continue;
    if (md5 != kEventArrayMd5 && md5 != "*") {
      *error = "event topic type " + datatype + " has md5sum " + md5 + ", expected " + kEventArrayMd5;
      return false;
    }
    *kind = candidate;
    return true;
  }
  *error = "unsupported event message type '" + datatype +
           "' (expected dvs_msgs/EventArray, dv_ros_msgs/EventArray or prophesee_event_msgs/EventArray)";
  return false;
}

std::vector<uint8_t> encodeEventPacket(const EventPacket& packet) {
  std::vector<uint8_t> out;
  out.reserve(4 + 8 + 4 + packet.frame_id.size() + 12 + packet.events.size() * kEventWireSize);
  Writer w(&out);
  w.put<uint32_t>(packet.seq);
  w.putTime(packet.stamp);
  w.put<uint32_t>(static_cast<uint32_t>(packet.frame_id.size()));
  out.insert(out.end(), packet.frame_id.begin(), packet.frame_id.end());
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
  Reader r(data, size);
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

}  // namespace e2vins
