// The estimator's outputs: the latest state propagated at IMU rate, the
// window's poses and landmarks, the camera extrinsic in use.
#include "e2vins/estimator/estimator.h"
#include "e2vins/estimator/pose_manifold.h"

namespace e2vins {

void Estimator::updateLatestState() {
  const int newest = window_.newest();
  latest_.restartFrom(window_.time(newest), window_.position(newest), window_.rotation(newest),
                      window_.velocity(newest), window_.accBias(newest), window_.gyroBias(newest), imu_.lastCut());
  // Replay the IMU that already arrived after the frame.
  for (const ImuSample& m : imu_.pending()) latest_.propagate(m, gravity_);
}

TimedPose Estimator::latestPose() const {
  TimedPose p;
  p.t = latest_.time() - td_;
  p.p = latest_.position();
  p.q = latest_.rotation();
  return p;
}

std::vector<TimedPose> Estimator::windowPoses() const {
  std::vector<TimedPose> out;
  for (int k = 0; k <= window_.newest(); ++k) {
    TimedPose p;
    p.t = window_.time(k) - td_;
    p.p = window_.position(k);
    p.q = window_.rotation(k);
    out.push_back(p);
  }
  return out;
}

std::map<int64_t, Eigen::Vector3d> Estimator::landmarks() const {
  std::map<int64_t, Eigen::Vector3d> out;
  if (!initialized_ || window_.newest() < 0) return out;
  const WindowPoses poses = windowPosesForFeatures();
  for (const auto& kv : features_.tracks())
    if (kv.second.inv_depth > 0 && kv.second.start_frame <= window_.newest())
      out[kv.first] = FeatureManager::worldPoint(kv.second, poses);
  return out;
}

Eigen::Matrix4d Estimator::bodyTCam() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = poseRotation(extrinsic_).toRotationMatrix();
  T.block<3, 1>(0, 3) = posePosition(extrinsic_);
  return T;
}

}  // namespace e2vins
