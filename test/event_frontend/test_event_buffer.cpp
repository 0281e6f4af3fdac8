#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "e2vins/event_frontend/event_buffer.h"

namespace e2vins {
namespace {

Event ev(double t, int x, int y) {
  Event e;
  e.t = t;
  e.x = static_cast<uint16_t>(x);
  e.y = static_cast<uint16_t>(y);
  return e;
}

TEST(EventBuffer, DropsEventsOutsideTheSensor) {
  EventBuffer buffer(346, 260);
  buffer.addPacket({ev(0.1, 0, 0), ev(0.2, 346, 5), ev(0.3, 5, 260), ev(0.4, 345, 259)});
  EXPECT_EQ(buffer.stats().out_of_sensor, 2u);
  EXPECT_EQ(buffer.stats().accepted, 2u);
  EXPECT_EQ(buffer.size(), 2u);
}

TEST(EventBuffer, DropsTimestampsGoingBackwardsInsideAndAcrossPackets) {
  EventBuffer buffer(100, 100);
  buffer.addPacket({ev(1.0, 1, 1), ev(1.1, 1, 1), ev(1.05, 1, 1), ev(1.1, 2, 2), ev(1.2, 1, 1)});
  EXPECT_EQ(buffer.stats().backwards_time, 1u);  // equal times are fine
  buffer.addPacket({ev(1.15, 1, 1), ev(1.3, 1, 1)});
  EXPECT_EQ(buffer.stats().backwards_time, 2u);
  EXPECT_EQ(buffer.stats().accepted, 5u);
  EXPECT_DOUBLE_EQ(buffer.newestTime(), 1.3);
  // What is kept is time ordered.
  const EventSpan all = buffer.window(0.0, 10.0);
  for (size_t i = 1; i < all.size; ++i) EXPECT_LE(all.data[i - 1].t, all.data[i].t);
}

TEST(EventBuffer, CountsEmptyPacketsAndInvalidTimes) {
  EventBuffer buffer(10, 10);
  buffer.addPacket(std::vector<Event>{});
  buffer.addPacket(nullptr, 0);
  buffer.addPacket({ev(std::numeric_limits<double>::quiet_NaN(), 1, 1), ev(0.5, 1, 1)});
  EXPECT_EQ(buffer.stats().packets, 3u);
  EXPECT_EQ(buffer.stats().empty_packets, 2u);
  EXPECT_EQ(buffer.stats().invalid_time, 1u);
  EXPECT_EQ(buffer.stats().accepted, 1u);
  EXPECT_EQ(buffer.stats().dropped(), 1u);
}

TEST(EventBuffer, WindowIsHalfOpenAtTheStart) {
  EventBuffer buffer(10, 10);
  std::vector<Event> packet;
  for (int i = 0; i <= 100; ++i) packet.push_back(ev(i * 0.01, 1, 1));
  buffer.addPacket(packet);
  const EventSpan w = buffer.window(0.2, 0.5);  // (0.2, 0.5]
  ASSERT_EQ(w.size, 30u);
  EXPECT_GT(w.data[0].t, 0.2);
  EXPECT_NEAR(w.data[w.size - 1].t, 0.5, 1e-12);
  EXPECT_TRUE(buffer.window(2.0, 3.0).empty());
  buffer.discardUpTo(0.5);
  EXPECT_EQ(buffer.size(), 50u);
  EXPECT_TRUE(buffer.window(0.2, 0.5).empty());
}

TEST(EventBuffer, RetentionBoundsMemoryAndABigJumpBackRestarts) {
  EventBuffer buffer(10, 10, /*retention=*/1.0, /*reset_jump=*/1.0);
  for (int k = 0; k < 50; ++k) {
    std::vector<Event> packet;
    for (int i = 0; i < 1000; ++i) packet.push_back(ev(k * 0.1 + i * 1e-4, 1, 1));
    buffer.addPacket(packet);
  }
  EXPECT_LE(buffer.size(), 11000u);
  EXPECT_GE(buffer.size(), 9000u);
  buffer.addPacket({ev(0.01, 1, 1), ev(0.02, 2, 2)});  // bag played again
  EXPECT_EQ(buffer.stats().time_resets, 1u);
  EXPECT_EQ(buffer.size(), 2u);
  EXPECT_EQ(buffer.stats().backwards_time, 0u);
}

}  // namespace
}  // namespace e2vins
