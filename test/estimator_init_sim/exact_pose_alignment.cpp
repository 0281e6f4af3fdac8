#include "exact_pose_alignment.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "e2vins/estimator/alignment.h"
#include "e2vins/estimator/initialization.h"
#include "window_imu.h"

namespace e2vins {
namespace init_sim {

ExactPoseAlignment alignExactPoses(const std::vector<double>& frame_times, const std::vector<ImuSample>& imu,
                                   const sim::Trajectory& truth, const Config& config) {
  ExactPoseAlignment out;
  const int n = static_cast<int>(frame_times.size());
  if (n < 3 || imu.empty()) {
    out.reason = "exact-pose alignment needs >= 3 frames and IMU samples";
    return out;
  }
  const Eigen::Matrix4d& T_bc = config.cameras.at(0).body_T_cam;
  const Eigen::Vector3d t_bc = T_bc.block<3, 1>(0, 3);

  // The SfM frame is the true world here, and its unit the metre.
  std::vector<Eigen::Quaterniond> q_sb(n);
  std::vector<Eigen::Vector3d> p_sc(n);
  std::vector<std::shared_ptr<ImuPreintegration>> pre = preintegrateWindow(frame_times, imu, config);
  for (int k = 0; k < n; ++k) {
    const sim::BodyState state = truth.at(frame_times[k]);
    q_sb[k] = state.q;
    p_sc[k] = state.p + state.q * t_bc;
  }

  // The initializer's sequence: gyro bias twice (the second after
  // repropagation), then the linear alignment with its own gates.
  const InitOptions defaults;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  for (int pass = 0; pass < 2; ++pass) {
    if (!solveGyroBias(q_sb, pre, &gyro_bias, &out.reason)) return out;
    for (int k = 1; k < n; ++k) pre[k]->repropagate(pre[k]->linearizedBa(), gyro_bias);
  }
  LinearAlignment alignment;
  if (!alignVisualInertial(q_sb, p_sc, pre, t_bc, config.g_norm, defaults.max_gravity_norm_error, &alignment,
                           &out.reason))
    return out;

  out.window.resize(n);
  for (int k = 0; k < n; ++k) {
    out.window[k].t = frame_times[k];
    out.window[k].q = q_sb[k];
    out.window[k].p = alignment.scale * p_sc[k] - q_sb[k] * t_bc;  // metric body position
  }
  const double cos_up = alignment.gravity_s.normalized().dot(Eigen::Vector3d::UnitZ());
  out.gravity_error_deg = std::acos(std::clamp(cos_up, -1.0, 1.0)) * 180.0 / M_PI;
  out.ok = true;
  return out;
}

}  // namespace init_sim
}  // namespace e2vins
