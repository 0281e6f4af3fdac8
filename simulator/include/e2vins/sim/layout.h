// Sensor layouts that mirror the real datasets: ECMD's left DAVIS346 and
// VIODE's cam0 (plus an event stream VIODE itself lacks), each with the right
// camera (cam1) that --stereo adds.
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

// Stereo baselines (m), cam0 to cam1 along cam0's +x: 2.6 px (ecmd) and 1.9 px
// (viode) of disparity at 10 m, measurable at street range, while the two
// views still overlap almost entirely.
constexpr double kEcmdStereoBaseline = 0.10;
constexpr double kViodeStereoBaseline = 0.05;

struct Layout {
  LayoutKind kind;
  PinholeCamera::Params camera;
  std::string camera_name;
  Eigen::Isometry3d body_T_cam;   // camera (cam0) in the body (IMU) frame
  // cam1 (--stereo): cam0's intrinsics, body_T_cam shifted along cam0's +x by
  // stereo_baseline without rotation, so the pair is rectified by construction.
  double stereo_baseline = 0.0;
  Eigen::Isometry3d body_T_cam1;
  std::string right_camera_name, right_image_topic, right_frame_id;
  Eigen::Matrix3d body_nominal;   // world <- body attitude at zero Euler angles
  std::string image_topic, imu_topic, event_topic, odometry_topic;  // odometry empty: none
  EventMessageKind event_kind;
  std::string frame_id;
  double frame_rate = 20.0;
};

Layout makeLayout(LayoutKind kind);

}  // namespace sim
}  // namespace e2vins
