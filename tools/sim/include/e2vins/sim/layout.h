// Sensor layouts that mirror the real datasets: ECMD's left DAVIS346 and
// VIODE's cam0 (plus an event stream VIODE itself lacks).
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/common/camera_model.h"
#include "e2vins/event_frontend/event_codec.h"

namespace e2vins {
namespace sim {

enum class LayoutKind { kEcmd, kViode };
const char* toString(LayoutKind kind);
bool parseLayout(const std::string& text, LayoutKind* kind);

struct Layout {
  LayoutKind kind;
  PinholeCamera::Params camera;
  std::string camera_name;
  Eigen::Isometry3d body_T_cam;   // camera in the body (IMU) frame
  Eigen::Matrix3d body_nominal;   // world <- body attitude at zero Euler angles
  std::string image_topic, imu_topic, event_topic, odometry_topic;  // odometry empty: none
  EventMessageKind event_kind;
  std::string frame_id;
  double frame_rate = 20.0;
};

Layout makeLayout(LayoutKind kind);

}  // namespace sim
}  // namespace e2vins
