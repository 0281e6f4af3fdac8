// The one sensor_msgs/Imu -> ImuSample conversion (common/nodes/imu_msg.h).
#include <gtest/gtest.h>

#include "imu_msg.h"

namespace e2vins {
namespace {

TEST(ImuMsg, FieldsAndStamp) {
  sensor_msgs::Imu msg;
  msg.header.stamp = ros::Time(1403636579, 763555527);
  msg.linear_acceleration.x = 9.81;
  msg.linear_acceleration.y = -0.25;
  msg.linear_acceleration.z = 0.5;
  msg.angular_velocity.x = 0.01;
  msg.angular_velocity.y = -0.02;
  msg.angular_velocity.z = 0.03;
  msg.orientation.w = 0.5;  // not used

  const ImuSample sample = imuSampleFromMessage(msg);
  EXPECT_DOUBLE_EQ(sample.t, msg.header.stamp.toSec());
  EXPECT_NEAR(sample.t, 1403636579.763555527, 1e-6);
  EXPECT_EQ(sample.acc, Eigen::Vector3d(9.81, -0.25, 0.5));
  EXPECT_EQ(sample.gyr, Eigen::Vector3d(0.01, -0.02, 0.03));
}

}  // namespace
}  // namespace e2vins
