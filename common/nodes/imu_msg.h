// sensor_msgs/Imu -> ImuSample, the one conversion used by every node, the
// offline runner and the tools. Header-only ROS adapter (not part of the
// libraries). Orientation and the covariances are not used.
#pragma once

#include <sensor_msgs/Imu.h>

#include "e2vins/common/types.h"

namespace e2vins {

inline ImuSample imuSampleFromMessage(const sensor_msgs::Imu& msg) {
  ImuSample sample;
  sample.t = msg.header.stamp.toSec();
  sample.acc = {msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z};
  sample.gyr = {msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z};
  return sample;
}

}  // namespace e2vins
