#include "e2vins/system/motion_snapshot.h"

#include <algorithm>
#include <cmath>

#include "e2vins/estimator/estimator.h"

namespace e2vins {

MotionSnapshot takeMotionSnapshot(const Estimator& estimator) {
  MotionSnapshot snapshot;
  snapshot.initialized = estimator.initialized();
  if (!snapshot.initialized) return snapshot;
  snapshot.pose = estimator.latestPose();
  snapshot.velocity = estimator.latestVelocity();
  snapshot.gyro_bias = estimator.latestGyroBias();
  snapshot.body_T_cam = estimator.bodyTCam();
  const auto& weights = estimator.featureWeights();
  for (const auto& kv : estimator.landmarks()) {
    snapshot.landmarks.push_back(kv.second);
    const auto w = weights.find(kv.first);
    snapshot.static_landmark.push_back(w == weights.end() || w->second.weight >= 0.5);
  }
  return snapshot;
}

bool motionHintAt(const MotionSnapshot& snapshot, const CameraModel* camera, double t, MotionHint* hint) {
  hint->feature_depths.clear();
  if (!snapshot.initialized) return false;
  const TimedPose& pose = snapshot.pose;
  hint->body_velocity = pose.q.conjugate() * snapshot.velocity;
  // Rotation is left as it was: over one frame it moves few landmarks out of
  // their depth neighbourhood, and the gyro compensation handles the rest.
  const double ahead = std::max(0.0, t - pose.t);
  const Eigen::Vector3d p_wb = pose.p + snapshot.velocity * ahead;
  const Eigen::Quaterniond q_wc = pose.q * Eigen::Quaterniond(Eigen::Matrix3d(snapshot.body_T_cam.topLeftCorner<3, 3>()));
  const Eigen::Vector3d p_wc = p_wb + pose.q * snapshot.body_T_cam.topRightCorner<3, 1>();
  std::vector<double> depths;
  for (size_t i = 0; i < snapshot.landmarks.size(); ++i) {
    const Eigen::Vector3d in_camera = q_wc.conjugate() * (snapshot.landmarks[i] - p_wc);
    const double depth = in_camera.z();
    if (!(depth > 0.1) || !std::isfinite(depth)) continue;
    depths.push_back(depth);
    if (!snapshot.static_landmark[i]) continue;
    Eigen::Vector2d pixel;
    if (camera && camera->project(in_camera, &pixel) && pixel.allFinite() && pixel.x() >= 0 && pixel.y() >= 0 &&
        pixel.x() < camera->width() && pixel.y() < camera->height())
      hint->feature_depths.push_back({pixel.x(), pixel.y(), depth});
  }
  if (depths.size() < 5) return false;
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  hint->median_depth = depths[depths.size() / 2];
  return true;
}

}  // namespace e2vins
