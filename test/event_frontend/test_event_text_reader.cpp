#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "e2vins/event_frontend/event_text_reader.h"

namespace e2vins {
namespace {

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(EventTextReader, ReadsEventsAndSkipsComments) {
  const std::string path = writeFile("events_ok.txt",
                                     "# t x y p\n"
                                     "0.000100 12 34 1\n"
                                     "\n"
                                     "0.000250 345 259 0\n"
                                     "  0.5\t7\t8\t-1\r\n");
  std::vector<Event> events;
  EventTextStats stats;
  std::string error;
  ASSERT_TRUE(readEventTextFile(path, &events, &stats, &error)) << error;
  ASSERT_EQ(events.size(), 3u);
  EXPECT_DOUBLE_EQ(events[0].t, 0.0001);
  EXPECT_EQ(events[0].x, 12);
  EXPECT_EQ(events[0].y, 34);
  EXPECT_TRUE(events[0].polarity);
  EXPECT_EQ(events[1].x, 345);
  EXPECT_FALSE(events[1].polarity);
  EXPECT_FALSE(events[2].polarity);  // -1
  EXPECT_EQ(stats.lines, 5u);
  EXPECT_EQ(stats.comment_lines, 2u);
  EXPECT_EQ(stats.bad_lines, 0u);
  EXPECT_TRUE(stats.first_error.empty());
}

TEST(EventTextReader, MalformedLinesAreCountedWithFileAndLineOfTheFirst) {
  const std::string path = writeFile("events_bad.txt",
                                     "0.1 1 2 1\n"
                                     "0.2 1 x 1\n"     // line 2: bad y
                                     "abc 1 2 1\n"     // bad t
                                     "0.3 -4 2 1\n"    // negative x
                                     "0.4 1 2 7\n"     // bad polarity
                                     "0.5 1 2\n"       // missing polarity
                                     "0.6 1 2 1 9\n"   // extra field
                                     "0.7 1.5 2 1\n"   // fractional x
                                     "0.8 70000 2 1\n" // x beyond uint16
                                     "nan 1 2 1\n"     // NaN time
                                     "0.9 3 4 0\n");
  std::vector<Event> events;
  EventTextStats stats;
  std::string error;
  ASSERT_TRUE(readEventTextFile(path, &events, &stats, &error));
  ASSERT_EQ(events.size(), 2u);
  EXPECT_DOUBLE_EQ(events[1].t, 0.9);
  EXPECT_EQ(stats.bad_lines, 9u);
  EXPECT_EQ(stats.first_error.rfind(path + ":2: ", 0), 0u) << stats.first_error;
  EXPECT_NE(stats.first_error.find("y"), std::string::npos);
  EXPECT_EQ(stats.first_error.find('\n'), std::string::npos);
}

TEST(EventTextReader, MissingFileIsOneLineError) {
  std::vector<Event> events;
  std::string error;
  EXPECT_FALSE(readEventTextFile("/nonexistent/events.txt", &events, nullptr, &error));
  EXPECT_NE(error.find("/nonexistent/events.txt"), std::string::npos);
  EXPECT_EQ(error.find('\n'), std::string::npos);
}

TEST(EventTextReader, ReadsInBatches) {
  std::string text;
  for (int i = 0; i < 2500; ++i) text += std::to_string(i * 1e-5) + " 1 1 1\n";
  const std::string path = writeFile("events_many.txt", text);
  EventTextReader reader;
  ASSERT_TRUE(reader.open(path, nullptr));
  std::vector<Event> batch;
  size_t total = 0, batches = 0;
  while (true) {
    batch.clear();
    if (!reader.readBatch(1000, &batch)) break;
    EXPECT_LE(batch.size(), 1000u);
    total += batch.size();
    ++batches;
  }
  EXPECT_EQ(total, 2500u);
  EXPECT_EQ(batches, 3u);
}

}  // namespace
}  // namespace e2vins
