#include "e2vins/sim/layout.h"

#include <cmath>

namespace e2vins {
namespace sim {

const char* toString(LayoutKind kind) { return kind == LayoutKind::kEcmd ? "ecmd" : "viode"; }

bool parseLayout(const std::string& text, LayoutKind* kind) {
  if (text == "ecmd") {
    *kind = LayoutKind::kEcmd;
  } else if (text == "viode") {
    *kind = LayoutKind::kViode;
  } else {
    return false;
  }
  return true;
}

namespace {
double deg(double d) { return d * M_PI / 180.0; }
}  // namespace

Layout makeLayout(LayoutKind kind) {
  Layout l;
  l.kind = kind;
  if (kind == LayoutKind::kEcmd) {
    // DAVIS346-like: small sensor, strong barrel distortion, IMU body frame
    // x forward / y left / z up, camera a few degrees off and a few cm away.
    l.camera = {346, 260, 262.4, 261.9, 173.2, 130.6, -0.39, 0.17, 2e-4, -3e-4};
    l.camera_name = "davis346_left";
    Eigen::Matrix3d flu_to_cam;
    flu_to_cam << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(deg(1.5), Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(deg(-2.0), Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(deg(2.5), Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    l.body_T_cam = Eigen::Isometry3d::Identity();
    l.body_T_cam.linear() = flu_to_cam * tilt;
    l.body_T_cam.translation() = Eigen::Vector3d(0.032, -0.014, 0.021);
    l.body_nominal = Eigen::Matrix3d::Identity();
    l.image_topic = "/DAVIS346_left/image";
    l.imu_topic = "/DAVIS346_left/imu";
    l.event_topic = "/DAVIS346_left/events";
    l.event_kind = EventMessageKind::kDvRos;
    l.frame_id = "DAVIS346_left";
    l.stereo_baseline = kEcmdStereoBaseline;
    l.right_camera_name = "davis346_right";
    l.right_image_topic = "/DAVIS346_right/image";
    l.right_frame_id = "DAVIS346_right";
  } else {
    l.camera = {752, 480, 376.0, 376.0, 376.0, 240.0, 0.0, 0.0, 0.0, 0.0};
    l.camera_name = "cam0";
    Eigen::Matrix3d r;
    r << 0, 0, 1, 1, 0, 0, 0, 1, 0;
    l.body_T_cam = Eigen::Isometry3d::Identity();
    l.body_T_cam.linear() = r;
    l.body_T_cam.translation() = Eigen::Vector3d(0.05, 0.02, -0.01);
    // With that extrinsic an upright forward camera needs a z-down body.
    l.body_nominal = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    l.image_topic = "/cam0/image_raw";
    l.imu_topic = "/imu0";
    l.event_topic = "/cam0/events";
    l.odometry_topic = "/odometry";
    l.event_kind = EventMessageKind::kDvs;
    l.frame_id = "cam0";
    l.stereo_baseline = kViodeStereoBaseline;
    l.right_camera_name = "cam1";
    l.right_image_topic = "/cam1/image_raw";
    l.right_frame_id = "cam1";
  }
  l.body_T_cam1 = l.body_T_cam * Eigen::Translation3d(l.stereo_baseline, 0.0, 0.0);
  return l;
}

}  // namespace sim
}  // namespace e2vins
