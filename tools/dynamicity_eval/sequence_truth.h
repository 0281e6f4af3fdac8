// Ground truth of a simulator sequence folder for evaluating the event front
// end: TUM poses (interpolated), body velocity by finite differences, and a
// rough depth model of the static street (ground plane z = 0 and the two
// facade planes y = const, as in the simulator's scene).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/common/camera_model.h"
#include "e2vins/common/types.h"
#include "e2vins/event_frontend/event_frontend.h"

namespace e2vins {

class PoseTruth {
 public:
  // Reads `t tx ty tz qx qy qz qw` lines; throws std::runtime_error naming
  // the file and line on bad input.
  explicit PoseTruth(const std::string& tum_path);

  bool covers(double t) const { return !poses_.empty() && t >= poses_.front().t && t <= poses_.back().t; }
  TimedPose at(double t) const;  // linear position, slerp rotation
  // Body-frame velocity at t by central differences over +-h.
  Eigen::Vector3d bodyVelocity(double t, double h = 0.005) const;

 private:
  std::vector<TimedPose> poses_;
};

struct StreetPlanes {
  double facade_y[2] = {7.5, -8.0};
  double max_depth = 80.0;  // beyond: treat as far
};

// Reads facade_y from the sequence's meta.json when present.
StreetPlanes readStreetPlanes(const std::string& meta_json_path);

// Depth samples on a grid (step px) of the plane model seen from the body
// pose: what a perfect depth hint of the static world looks like.
std::vector<FeatureDepth> planeDepthSamples(const CameraModel& camera, const Eigen::Matrix4d& body_T_cam,
                                            const TimedPose& body, const StreetPlanes& planes, int step);

}  // namespace e2vins
