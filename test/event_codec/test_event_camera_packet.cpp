// event_camera_msgs/EventPacket: wire format, EVT 3.0 and mono decoding,
// the stream state across packets, malformed input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "e2vins/event_frontend/event_camera_packet.h"
#include "e2vins/event_frontend/event_codec.h"

namespace e2vins {
namespace {

struct SensorEvent {
  uint64_t t_us;  // sensor time, may exceed the 24-bit counter
  uint16_t x, y;
  bool polarity;
};

// EVT 3.0 words for time-ordered events, one EVT_ADDR_X per event; for each
// word, the index of the event it emits (-1 for state words).
struct Evt3Stream {
  std::vector<uint16_t> words;
  std::vector<int> emits;
};

Evt3Stream encodeEvt3(const std::vector<SensorEvent>& events) {
  Evt3Stream s;
  auto put = [&](uint16_t w, int e) {
    s.words.push_back(w);
    s.emits.push_back(e);
  };
  int64_t high = -1, low = -1, y = -1;
  for (size_t i = 0; i < events.size(); ++i) {
    const SensorEvent& e = events[i];
    const int64_t counter = static_cast<int64_t>(e.t_us & 0xFFFFFF);
    if ((counter >> 12) != high) {
      high = counter >> 12;
      put(static_cast<uint16_t>(0x8000 | high), -1);
      low = -1;
    }
    if ((counter & 0xFFF) != low) {
      low = counter & 0xFFF;
      put(static_cast<uint16_t>(0x6000 | low), -1);
    }
    if (e.y != y) {
      y = e.y;
      put(static_cast<uint16_t>(0x0000 | e.y), -1);
    }
    put(static_cast<uint16_t>(0x2000 | (e.polarity ? 0x800 : 0) | e.x), static_cast<int>(i));
  }
  return s;
}

std::vector<uint8_t> toBytes(const std::vector<uint16_t>& words, bool big_endian = false) {
  std::vector<uint8_t> out;
  for (uint16_t w : words) {
    const uint8_t lo = w & 0xFF, hi = w >> 8;
    out.push_back(big_endian ? hi : lo);
    out.push_back(big_endian ? lo : hi);
  }
  return out;
}

TEST(EventCameraPacket, WireRoundTripAndMalformedBuffers) {
  EventCameraPacket p;
  p.header_seq = 9;
  p.stamp = 1700000000.25;
  p.frame_id = "camera";
  p.height = 720;
  p.width = 1280;
  p.seq = 123456789012ull;
  p.time_base = 42;
  p.encoding = "evt3";
  p.is_bigendian = false;
  p.events = {1, 2, 3, 4, 5, 6};
  const std::vector<uint8_t> bytes = serializeEventCameraPacket(p);
  EventCameraPacket q;
  std::string error;
  ASSERT_TRUE(parseEventCameraPacket(bytes.data(), bytes.size(), &q, &error)) << error;
  EXPECT_EQ(q.header_seq, 9u);
  EXPECT_DOUBLE_EQ(q.stamp, p.stamp);
  EXPECT_EQ(q.frame_id, "camera");
  EXPECT_EQ(q.height, 720u);
  EXPECT_EQ(q.width, 1280u);
  EXPECT_EQ(q.seq, p.seq);
  EXPECT_EQ(q.time_base, 42u);
  EXPECT_EQ(q.encoding, "evt3");
  EXPECT_FALSE(q.is_bigendian);
  EXPECT_EQ(q.events, p.events);
  for (size_t n = 0; n < bytes.size(); ++n) {
    EXPECT_FALSE(parseEventCameraPacket(bytes.data(), n, &q, &error)) << "prefix of " << n << " bytes";
    EXPECT_FALSE(error.empty());
  }
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_FALSE(parseEventCameraPacket(longer.data(), longer.size(), &q, &error));
  EXPECT_NE(error.find("after its event array"), std::string::npos) << error;
}

TEST(Evt3Decoder, StreamCutAnywhereAcrossCounterRolloversDecodesEveryEvent) {
  // 40 s of events: the 24-bit microsecond counter wraps twice (16.8 s).
  std::mt19937 rng(5);
  std::vector<SensorEvent> events;
  uint64_t t = 3000;
  while (t < 40000000) {
    t += std::uniform_int_distribution<uint64_t>(0, 9000)(rng);
    events.push_back({t, static_cast<uint16_t>(rng() % 1280), static_cast<uint16_t>(rng() % 720),
                      (rng() & 1) != 0});
  }
  const Evt3Stream stream = encodeEvt3(events);
  // Packets of random length; the driver stamps each with the host time of
  // its first event (here: exact, 1000 s + sensor time).
  Evt3Decoder decoder;
  std::vector<Event> decoded;
  size_t at = 0;
  while (at < stream.words.size()) {
    const size_t n = std::min<size_t>(stream.words.size() - at, 1 + rng() % 40);
    int first = -1;
    for (size_t i = at; i < at + n && first < 0; ++i) first = stream.emits[i];
    const double stamp = first >= 0 ? 1000.0 + events[first].t_us * 1e-6 : 0.0;
    const std::vector<uint16_t> words(stream.words.begin() + at, stream.words.begin() + at + n);
    const std::vector<uint8_t> bytes = toBytes(words);
    decoder.decode(bytes.data(), bytes.size(), false, stamp, &decoded);
    at += n;
  }
  ASSERT_EQ(decoded.size(), events.size());
  for (size_t i = 0; i < events.size(); ++i) {
    ASSERT_EQ(decoded[i].x, events[i].x) << i;
    ASSERT_EQ(decoded[i].y, events[i].y) << i;
    ASSERT_EQ(decoded[i].polarity, events[i].polarity) << i;
    ASSERT_NEAR(decoded[i].t, 1000.0 + events[i].t_us * 1e-6, 1e-9) << i;
  }
  EXPECT_EQ(decoder.sensorTimeUs(), events.back().t_us);
}

TEST(Evt3Decoder, JitteryHostStampsGiveSmoothTimesThatNeverGoBack) {
  // A driver stamps each packet with the host time it arrived: here 3 ms
  // late with +-2 ms of jitter, and the sensor clock runs 50 ppm fast.
  std::mt19937 rng(8);
  std::vector<SensorEvent> events;
  for (uint64_t t = 1000; t < 20000000; t += 200 + rng() % 400)
    events.push_back({t, static_cast<uint16_t>(rng() % 346), static_cast<uint16_t>(rng() % 260), true});
  const Evt3Stream stream = encodeEvt3(events);
  auto host = [](uint64_t sensor_us) { return 500.0 + sensor_us * 1e-6 / (1.0 + 50e-6); };
  Evt3Decoder decoder;
  std::vector<Event> decoded;
  std::uniform_real_distribution<double> jitter(-0.002, 0.002);
  for (size_t at = 0; at < stream.words.size(); at += 300) {
    const size_t n = std::min<size_t>(300, stream.words.size() - at);
    int first = -1;
    for (size_t i = at; i < at + n && first < 0; ++i) first = stream.emits[i];
    const double stamp = first >= 0 ? host(events[first].t_us) + 0.003 + jitter(rng) : 0.0;
    const std::vector<uint8_t> bytes = toBytes({stream.words.begin() + at, stream.words.begin() + at + n});
    decoder.decode(bytes.data(), bytes.size(), false, stamp, &decoded);
  }
  ASSERT_EQ(decoded.size(), events.size());
  double worst = 0.0;
  for (size_t i = 0; i < decoded.size(); ++i) {
    if (i > 0) {
      ASSERT_GE(decoded[i].t, decoded[i - 1].t) << "time went back at event " << i;
    }
    if (events[i].t_us > 2000000) worst = std::max(worst, std::abs(decoded[i].t - host(events[i].t_us) - 0.003));
  }
  std::printf("  worst error after the first 2 s: %.3f ms (jitter +-2 ms)\n", worst * 1e3);
  EXPECT_LT(worst, 0.001);
}

TEST(Evt3Decoder, VectorsBigEndianAndEventsBeforeAnyTime) {
  // Row and events before the first time words: their time is unknown.
  const std::vector<uint16_t> words = {
      0x0000 | 17,           // y = 17
      0x2000 | 5,            // event at x = 5: skipped, no time yet
      0x8000 | 0x001,        // time high
      0x6000 | 0x002,        // time low: t = 0x1002 us
      0x3000 | 0x800 | 100,  // vector base x = 100, ON
      0x4000 | 0x805,        // 12 columns: bits 0, 2, 11 -> x 100, 102, 111
      0x5000 | 0x081,        // 8 columns from 112: bits 0, 7 -> x 112, 119
      0x2000 | 300,          // single OFF event at x = 300
  };
  for (bool big_endian : {false, true}) {
    Evt3Decoder decoder;
    std::vector<Event> out;
    const std::vector<uint8_t> bytes = toBytes(words, big_endian);
    EXPECT_EQ(decoder.decode(bytes.data(), bytes.size(), big_endian, 5.0, &out), 6u);
    ASSERT_EQ(out.size(), 6u);
    const uint16_t xs[] = {100, 102, 111, 112, 119, 300};
    for (size_t i = 0; i < 6; ++i) {
      EXPECT_EQ(out[i].x, xs[i]);
      EXPECT_EQ(out[i].y, 17);
      EXPECT_EQ(out[i].polarity, i < 5);
      EXPECT_DOUBLE_EQ(out[i].t, 5.0);
    }
    EXPECT_EQ(decoder.sensorTimeUs(), 0x1002u);
  }
}

TEST(MonoEvents, DecodesFieldsAndRefusesPartialWords) {
  EventCameraPacket p;
  p.stamp = 20.0;
  p.encoding = "mono";
  auto word = [](bool pol, uint64_t y, uint64_t x, uint64_t dt_ns) {
    return (uint64_t{pol} << 63) | (y << 48) | (x << 32) | dt_ns;
  };
  const uint64_t values[] = {word(true, 479, 751, 0), word(false, 0, 3, 2500000), word(true, 32767, 65535, 4294967295u)};
  for (bool big_endian : {false, true}) {
    p.is_bigendian = big_endian;
    p.events.clear();
    for (uint64_t v : values)
      for (int b = 0; b < 8; ++b) p.events.push_back(static_cast<uint8_t>(v >> (8 * (big_endian ? 7 - b : b))));
    std::vector<Event> out;
    std::string error;
    ASSERT_TRUE(decodeMonoEvents(p, &out, &error)) << error;
    ASSERT_EQ(out.size(), 3u);
    EXPECT_TRUE(out[0].polarity);
    EXPECT_EQ(out[0].x, 751);
    EXPECT_EQ(out[0].y, 479);
    EXPECT_DOUBLE_EQ(out[0].t, 20.0);
    EXPECT_FALSE(out[1].polarity);
    EXPECT_EQ(out[1].x, 3);
    EXPECT_NEAR(out[1].t, 20.0025, 1e-12);
    EXPECT_EQ(out[2].x, 65535);
    EXPECT_EQ(out[2].y, 32767);
    EXPECT_NEAR(out[2].t, 20.0 + 4.294967295, 1e-9);
  }
  p.events.push_back(0);
  std::vector<Event> out;
  std::string error;
  EXPECT_FALSE(decodeMonoEvents(p, &out, &error));
  EXPECT_NE(error.find("8-byte"), std::string::npos) << error;
}

TEST(EventMessageDecoder, RecognizesEventPacketsAndRefusesOtherEncodings) {
  EventMessageKind kind;
  std::string error;
  ASSERT_TRUE(recognizeEventArrayType("event_camera_msgs/EventPacket", kEventCameraPacketMd5, &kind, &error));
  EXPECT_EQ(kind, EventMessageKind::kEventCameraPacket);
  EXPECT_FALSE(recognizeEventArrayType("event_camera_msgs/EventPacket", kEventArrayMd5, &kind, &error));
  EXPECT_NE(error.find(kEventCameraPacketMd5), std::string::npos) << error;

  EventCameraPacket p;
  p.stamp = 3.0;
  p.width = 640;
  p.height = 480;
  p.encoding = "evt3";
  p.events = toBytes({0x8000, 0x6000 | 7, 0x0000 | 9, 0x2000 | 0x800 | 4});
  EventMessageDecoder decoder;
  EventPacket packet;
  std::vector<uint8_t> bytes = serializeEventCameraPacket(p);
  ASSERT_TRUE(decoder.decode(kind, bytes.data(), bytes.size(), &packet, &error)) << error;
  EXPECT_DOUBLE_EQ(packet.stamp, 3.0);
  EXPECT_EQ(packet.width, 640u);
  ASSERT_EQ(packet.events.size(), 1u);
  EXPECT_EQ(packet.events[0].x, 4);
  EXPECT_EQ(packet.events[0].y, 9);

  p.encoding = "trigger";
  bytes = serializeEventCameraPacket(p);
  EXPECT_FALSE(decoder.decode(kind, bytes.data(), bytes.size(), &packet, &error));
  EXPECT_NE(error.find("'trigger'"), std::string::npos) << error;
  bytes.resize(bytes.size() - 1);
  EXPECT_FALSE(decoder.decode(kind, bytes.data(), bytes.size(), &packet, &error));
}

}  // namespace
}  // namespace e2vins
