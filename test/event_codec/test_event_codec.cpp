// EventArray wire codec: round trip, hand-made buffers, malformed buffers.
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "e2vins/event_frontend/event_codec.h"

namespace e2vins {
namespace {

std::vector<uint8_t> bytes(std::initializer_list<int> values) {
  std::vector<uint8_t> out;
  for (int v : values) out.push_back(static_cast<uint8_t>(v));
  return out;
}

TEST(EventCodec, HandMadeBufferDecodes) {
  // seq=7, stamp=(2 s, 500000000 ns), frame_id="ab", height=260, width=346, 1 event
  // x=3, y=258, ts=(2 s, 250000000 ns), polarity=1.
  const std::vector<uint8_t> buffer =
      bytes({7, 0, 0, 0, 2, 0, 0, 0, 0x00, 0x65, 0xcd, 0x1d, 2, 0, 0, 0, 'a', 'b', 4, 1, 0, 0, 0x5a, 1, 0, 0,
             1, 0, 0, 0, 3, 0, 2, 1, 2, 0, 0, 0, 0x80, 0xb2, 0xe6, 0x0e, 1});
  EventPacket packet;
  std::string error;
  ASSERT_TRUE(decodeEventPacket(buffer.data(), buffer.size(), &packet, &error)) << error;
  EXPECT_EQ(packet.seq, 7u);
  EXPECT_DOUBLE_EQ(packet.stamp, 2.5);
  EXPECT_EQ(packet.frame_id, "ab");
  EXPECT_EQ(packet.height, 260u);
  EXPECT_EQ(packet.width, 346u);
  ASSERT_EQ(packet.events.size(), 1u);
  EXPECT_EQ(packet.events[0].x, 3);
  EXPECT_EQ(packet.events[0].y, 258);
  EXPECT_NEAR(packet.events[0].t, 2.25, 1e-9);
  EXPECT_TRUE(packet.events[0].polarity);
  EXPECT_EQ(encodeEventPacket(packet), buffer);
}

TEST(EventCodec, RoundTripKeepsNanosecondTimes) {
  std::mt19937 rng(3);
  EventPacket packet;
  packet.stamp = 1600000000.123456789;
  packet.width = 346;
  packet.height = 260;
  for (int i = 0; i < 1000; ++i) {
    Event e;
    e.t = 1600000000.0 + i * 1e-5 + 3e-9;
    e.x = rng() % 346;
    e.y = rng() % 260;
    e.polarity = rng() % 2;
    packet.events.push_back(e);
  }
  const auto buffer = encodeEventPacket(packet);
  EXPECT_EQ(buffer.size(), 4u + 8 + 4 + 12 + 1000 * 13);
  EventPacket decoded;
  std::string error;
  ASSERT_TRUE(decodeEventPacket(buffer.data(), buffer.size(), &decoded, &error)) << error;
  ASSERT_EQ(decoded.events.size(), packet.events.size());
  for (size_t i = 0; i < packet.events.size(); ++i) {
    EXPECT_EQ(decoded.events[i].x, packet.events[i].x);
    EXPECT_EQ(decoded.events[i].polarity, packet.events[i].polarity);
    EXPECT_NEAR(decoded.events[i].t, packet.events[i].t, 2e-9);
  }
}

TEST(EventCodec, EveryTruncationIsRefusedWithoutReadingPastTheEnd) {
  EventPacket packet;
  packet.frame_id = "davis";
  packet.events.resize(3);
  const auto buffer = encodeEventPacket(packet);
  for (size_t size = 0; size < buffer.size(); ++size) {
    // A heap copy of exactly `size` bytes lets AddressSanitizer catch over-reads.
    std::vector<uint8_t> truncated(buffer.begin(), buffer.begin() + size);
    EventPacket decoded;
    std::string error;
    EXPECT_FALSE(decodeEventPacket(truncated.data(), truncated.size(), &decoded, &error)) << size;
    EXPECT_FALSE(error.empty());
  }
}

TEST(EventCodec, HugeDeclaredCountsAreRefused) {
  EventPacket packet;
  auto buffer = encodeEventPacket(packet);
  // Event count field (last 4 bytes) claims 2^32 - 1 events.
  std::memset(buffer.data() + buffer.size() - 4, 0xff, 4);
  EventPacket decoded;
  std::string error;
  EXPECT_FALSE(decodeEventPacket(buffer.data(), buffer.size(), &decoded, &error));
  // frame_id length claims 2^32 - 1 bytes.
  buffer = encodeEventPacket(packet);
  std::memset(buffer.data() + 12, 0xff, 4);
  EXPECT_FALSE(decodeEventPacket(buffer.data(), buffer.size(), &decoded, &error));
  EXPECT_NE(error.find("frame_id"), std::string::npos) << error;
}

TEST(EventCodec, TrailingBytesAreRefused) {
  EventPacket packet;
  packet.events.resize(2);
  auto buffer = encodeEventPacket(packet);
  buffer.push_back(0);
  EventPacket decoded;
  std::string error;
  EXPECT_FALSE(decodeEventPacket(buffer.data(), buffer.size(), &decoded, &error));
}

TEST(EventCodec, RecognizesTheThreeTypesAndRefusesOthers) {
  EventMessageKind kind;
  std::string error;
  EXPECT_TRUE(recognizeEventArrayType("dv_ros_msgs/EventArray", kEventArrayMd5, &kind, &error));
  EXPECT_EQ(kind, EventMessageKind::kDvRos);
  EXPECT_TRUE(recognizeEventArrayType("dvs_msgs/EventArray", kEventArrayMd5, &kind, &error));
  EXPECT_EQ(kind, EventMessageKind::kDvs);
  EXPECT_TRUE(recognizeEventArrayType("prophesee_event_msgs/EventArray", kEventArrayMd5, &kind, &error));
  EXPECT_EQ(kind, EventMessageKind::kProphesee);
  EXPECT_FALSE(recognizeEventArrayType("sensor_msgs/Image", "060021388200f6f0f447d0fcd9c64743", &kind, &error));
  EXPECT_NE(error.find("sensor_msgs/Image"), std::string::npos);
  EXPECT_FALSE(recognizeEventArrayType("dvs_msgs/EventArray", "0123456789abcdef0123456789abcdef", &kind, &error));
  EXPECT_NE(error.find("md5"), std::string::npos);
}

TEST(EventCodec, DefinitionNamesItsOwnPackage) {
  EXPECT_NE(eventArrayDefinition(EventMessageKind::kDvRos).find("MSG: dv_ros_msgs/Event\n"), std::string::npos);
  EXPECT_NE(eventArrayDefinition(EventMessageKind::kDvs).find("MSG: dvs_msgs/Event\n"), std::string::npos);
}

}  // namespace
}  // namespace e2vins
