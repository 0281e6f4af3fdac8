// Pipeline-level fault handling without a bag: IMU samples and
// event packets with faults go straight into e2vins::Pipeline and the
// counters of PipelineStats are checked kind by kind.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "e2vins/common/config.h"
#include "e2vins/system/pipeline.h"

namespace e2vins {
namespace {

Config ecmdConfig() { return loadConfig(std::string(E2VINS_SOURCE_DIR) + "/config/ecmd/ecmd_left_mono_imu.yaml"); }

ImuSample still(double t) {
  ImuSample s;
  s.t = t;
  s.acc = Eigen::Vector3d(0, 0, 9.81);
  return s;
}

uint64_t count(const PipelineStats& stats, const std::string& kind) {
  const auto it = stats.dropped.find(kind);
  return it == stats.dropped.end() ? 0 : it->second;
}

// 200 Hz samples in [t0, t1).
void feedImu(Pipeline* pipeline, double t0, double t1) {
  for (int i = 0; t0 + i * 0.005 < t1 - 1e-9; ++i) pipeline->addImu(still(t0 + i * 0.005));
}

std::vector<Event> packet(double t0, int n, int x = 10, int y = 10) {
  std::vector<Event> events(n);
  for (int i = 0; i < n; ++i) {
    events[i].t = t0 + 1e-5 * i;
    events[i].x = static_cast<uint16_t>(x);
    events[i].y = static_cast<uint16_t>(y);
  }
  return events;
}

TEST(PipelineFaults, BadImuSamplesAreCountedByKind) {
  Pipeline pipeline(ecmdConfig(), nullptr);
  feedImu(&pipeline, 100.0, 101.0);
  ImuSample nan_sample = still(101.0);
  nan_sample.acc.x() = std::numeric_limits<double>::quiet_NaN();
  pipeline.addImu(nan_sample);
  ImuSample inf_sample = still(101.001);
  inf_sample.gyr.z() = std::numeric_limits<double>::infinity();
  pipeline.addImu(inf_sample);
  pipeline.addImu(still(100.995));  // duplicate of the last good one
  pipeline.addImu(still(100.9));    // backwards, too little for a restart
  ImuSample saturated = still(101.005);
  saturated.acc.x() = 200.0;
  pipeline.addImu(saturated);
  const PipelineStats& stats = pipeline.stats();
  EXPECT_EQ(count(stats, "imu_not_finite"), 2u);
  EXPECT_EQ(count(stats, "imu_duplicate_time"), 1u);
  EXPECT_EQ(count(stats, "imu_backwards_time"), 1u);
  EXPECT_EQ(count(stats, "imu_saturated_kept"), 1u);
  EXPECT_EQ(stats.imu_samples, 201u);  // the saturated one is kept
  EXPECT_EQ(stats.resets, 0u);
}

TEST(PipelineFaults, ShortGapIsBridgedLongGapResets) {
  Pipeline pipeline(ecmdConfig(), nullptr);
  feedImu(&pipeline, 100.0, 101.0);
  feedImu(&pipeline, 101.5, 102.0);  // 0.5 s gap
  EXPECT_EQ(count(pipeline.stats(), "imu_gap_bridged_kept"), 1u);
  EXPECT_EQ(pipeline.stats().resets, 0u);
  feedImu(&pipeline, 107.0, 108.0);  // 5 s gap
  EXPECT_EQ(count(pipeline.stats(), "imu_gap_reset"), 1u);
  ASSERT_EQ(pipeline.stats().resets, 1u);
  EXPECT_NE(pipeline.stats().reset_reasons[0].find("IMU gap of 5.0"), std::string::npos);
  // After the reset the stream goes on: the samples are accepted again.
  EXPECT_EQ(pipeline.stats().imu_samples, 200u + 100u + 200u);
}

TEST(PipelineFaults, TimeJumpBackResetsOnceAndAcceptsTheNewStream) {
  Pipeline pipeline(ecmdConfig(), nullptr);
  feedImu(&pipeline, 100.0, 102.0);
  feedImu(&pipeline, 100.0, 102.0);  // the same stream again (looped bag)
  EXPECT_EQ(pipeline.stats().resets, 1u);
  EXPECT_EQ(pipeline.stats().imu_samples, 800u);
  EXPECT_EQ(count(pipeline.stats(), "imu_backwards_time"), 0u);
}

TEST(PipelineFaults, EventPacketsAreSanitized) {
  Pipeline pipeline(ecmdConfig(), nullptr);
  feedImu(&pipeline, 100.0, 101.0);
  pipeline.addEvents({});
  pipeline.addEvents(packet(100.9, 50));
  std::vector<Event> outside = packet(100.95, 20);
  outside[3].x = 346;  // width of the DAVIS346
  outside[4].y = 260;
  pipeline.addEvents(outside);
  std::vector<Event> backwards = packet(100.96, 20);
  backwards[5].t = 100.5;
  pipeline.addEvents(backwards);
  pipeline.addEvents(packet(200.0, 20));  // far in the future: would make every later event "backwards"
  pipeline.addEvents(packet(100.97, 20));
  const PipelineStats& stats = pipeline.stats();
  EXPECT_EQ(count(stats, "events_empty_packet"), 1u);
  EXPECT_EQ(count(stats, "events_out_of_sensor"), 2u);
  EXPECT_EQ(count(stats, "events_backwards_time"), 1u);
  EXPECT_EQ(count(stats, "events_far_from_imu_time"), 1u);
  EXPECT_EQ(stats.event_packets, 6u);
}

}  // namespace
}  // namespace e2vins
