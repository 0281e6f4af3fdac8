// A rectified synthetic stereo rig for the stereo matcher tests: two
// undistorted pinholes, cam1 `baseline` m along cam0's x axis, no rotation.
// A fronto-parallel plane at depth Z then shows in cam1 shifted by the
// constant disparity fx * baseline / Z (plus the principal point offset).
#pragma once

#include <memory>

#include "e2vins/common/camera_model.h"
#include "e2vins/common/config.h"
#include "tracker_test_util.h"

namespace e2vins {
namespace test {

struct StereoRig {
  int width = 752, height = 480;
  double focal = 376.0;
  double baseline = 0.1;  // m
  // cam1's principal point sits this far right of cam0's: observations
  // undistorted through the wrong model would show it.
  double right_cx_offset = 5.0;

  double disparity(double depth) const { return focal * baseline / depth; }
  // Column shift from cam0 to cam1 of a point of the plane at `depth`
  // (right u = left u + this): the Scene::view argument of the right image.
  double rightViewShift(double depth) const { return right_cx_offset - disparity(depth); }
};

inline Config makeStereoConfig(const StereoRig& rig = StereoRig()) {
  Config config = makeTrackerConfig(rig.width, rig.height);
  PinholeCamera::Params p;
  p.width = rig.width;
  p.height = rig.height;
  p.fx = p.fy = rig.focal;
  p.cx = 0.5 * rig.width;
  p.cy = 0.5 * rig.height;
  config.cameras[0].model = std::make_shared<PinholeCamera>(p);
  p.cx += rig.right_cx_offset;
  CameraConfig right;
  right.model = std::make_shared<PinholeCamera>(p);
  right.body_T_cam = config.cameras[0].body_T_cam;
  right.body_T_cam(0, 3) += rig.baseline;
  config.cameras.push_back(right);
  config.num_of_cam = 2;
  config.image1_topic = "/cam1/image_raw";
  return config;
}

}  // namespace test
}  // namespace e2vins
