#include <gtest/gtest.h>

#include "feature_msg.h"

namespace e2vins {
namespace {

FeatureFrame sampleFrame() {
  FeatureFrame frame;
  frame.t = 1234.5678901;
  for (int i = 0; i < 5; ++i) {
    FeatureObservation f;
    f.id = 1000 + 7 * i;
    f.camera = i % 2;
    f.u = 10.25 + i;
    f.v = 300.5 - i;
    f.x = -0.3 + 0.1 * i;
    f.y = 0.2 - 0.05 * i;
    f.vx = 0.01 * i;
    f.vy = -0.02 * i;
    f.dynamicity = 0.2 * i;
    frame.features.push_back(f);
  }
  return frame;
}

TEST(FeatureMsg, VinsLayout) {
  const sensor_msgs::PointCloud msg = feature_msg::toMsg(sampleFrame());
  EXPECT_EQ(msg.header.frame_id, "world");
  ASSERT_EQ(msg.points.size(), 5u);
  EXPECT_FLOAT_EQ(msg.points[2].z, 1.0f);
  ASSERT_EQ(msg.channels.size(), 7u);
  const char* order[] = {"id_of_point", "u_of_point", "v_of_point", "velocity_x_of_point",
                         "velocity_y_of_point", "camera_of_point", "dynamicity_of_point"};
  for (int c = 0; c < 7; ++c) EXPECT_EQ(msg.channels[c].name, order[c]);
  EXPECT_FLOAT_EQ(msg.channels[0].values[3], 1021.0f);
  EXPECT_FLOAT_EQ(msg.channels[1].values[3], 13.25f);
}

TEST(FeatureMsg, RoundTrip) {
  const FeatureFrame in = sampleFrame();
  FeatureFrame out;
  std::string error;
  ASSERT_TRUE(feature_msg::fromMsg(feature_msg::toMsg(in), &out, &error)) << error;
  EXPECT_NEAR(out.t, in.t, 1e-9);
  ASSERT_EQ(out.features.size(), in.features.size());
  for (size_t i = 0; i < in.features.size(); ++i) {
    const FeatureObservation &a = in.features[i], &b = out.features[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.camera, b.camera);
    EXPECT_NEAR(a.u, b.u, 1e-4);
    EXPECT_NEAR(a.v, b.v, 1e-4);
    EXPECT_NEAR(a.x, b.x, 1e-6);
    EXPECT_NEAR(a.y, b.y, 1e-6);
    EXPECT_NEAR(a.vx, b.vx, 1e-6);
    EXPECT_NEAR(a.vy, b.vy, 1e-6);
    EXPECT_NEAR(a.dynamicity, b.dynamicity, 1e-6);
  }
}

// Stereo: a feature seen by both cameras is two points with one id, told
// apart by camera_of_point only; both must come through as they were.
TEST(FeatureMsg, StereoPairKeepsOneIdInTwoCameras) {
  FeatureFrame in;
  in.t = 12.5;
  FeatureObservation left;
  left.id = 4242;
  left.u = 100.25;
  left.x = -0.2;
  left.vx = 0.3;
  left.dynamicity = 0.6;
  FeatureObservation right = left;
  right.camera = 1;
  right.u = 88.5;
  right.x = -0.25;
  right.vx = 0.0;
  in.features = {left, right};
  FeatureFrame out;
  std::string error;
  ASSERT_TRUE(feature_msg::fromMsg(feature_msg::toMsg(in), &out, &error)) << error;
  ASSERT_EQ(out.features.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(out.features[c].id, 4242);
    EXPECT_EQ(out.features[c].camera, c);
    EXPECT_NEAR(out.features[c].u, in.features[c].u, 1e-4);
    EXPECT_NEAR(out.features[c].x, in.features[c].x, 1e-6);
    EXPECT_NEAR(out.features[c].vx, in.features[c].vx, 1e-6);
    EXPECT_NEAR(out.features[c].dynamicity, 0.6, 1e-6);
  }
}

TEST(FeatureMsg, PlainVinsMessageWithoutOurChannels) {
  sensor_msgs::PointCloud msg = feature_msg::toMsg(sampleFrame());
  msg.channels.resize(5);
  FeatureFrame out;
  std::string error;
  ASSERT_TRUE(feature_msg::fromMsg(msg, &out, &error)) << error;
  for (const FeatureObservation& f : out.features) {
    EXPECT_EQ(f.camera, 0);
    EXPECT_EQ(f.dynamicity, 0.0);
  }
}

TEST(FeatureMsg, MalformedMessagesAreRefused) {
  const FeatureFrame untouched = sampleFrame();
  auto expectRefused = [&](const sensor_msgs::PointCloud& msg, const std::string& needle) {
    FeatureFrame out = untouched;
    std::string error;
    EXPECT_FALSE(feature_msg::fromMsg(msg, &out, &error));
    EXPECT_NE(error.find(needle), std::string::npos) << error;
    EXPECT_EQ(out.features.size(), untouched.features.size()) << "output changed on failure";
  };
  sensor_msgs::PointCloud missing = feature_msg::toMsg(sampleFrame());
  missing.channels.erase(missing.channels.begin() + 2);  // v_of_point
  expectRefused(missing, "v_of_point");

  sensor_msgs::PointCloud short_channel = feature_msg::toMsg(sampleFrame());
  short_channel.channels[3].values.pop_back();
  expectRefused(short_channel, "velocity_x_of_point");

  sensor_msgs::PointCloud short_extra = feature_msg::toMsg(sampleFrame());
  short_extra.channels[6].values.clear();
  expectRefused(short_extra, "dynamicity_of_point");

  sensor_msgs::PointCloud bad_id = feature_msg::toMsg(sampleFrame());
  bad_id.channels[0].values[1] = -3.0f;
  expectRefused(bad_id, "id");

  sensor_msgs::PointCloud bad_point = feature_msg::toMsg(sampleFrame());
  bad_point.points[0].x = std::nanf("");
  expectRefused(bad_point, "point 0");

  sensor_msgs::PointCloud no_channels;
  no_channels.points.resize(2);
  expectRefused(no_channels, "missing channel");
}

}  // namespace
}  // namespace e2vins
