#include "window_metrics.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace e2vins {
namespace init_sim {

WindowScale windowScale(const std::vector<TimedPose>& window, const sim::Trajectory& truth) {
  WindowScale out;
  const int n = static_cast<int>(window.size());
  if (n < 3) return out;
  Eigen::Matrix3Xd est(3, n), ref(3, n);
  for (int k = 0; k < n; ++k) {
    est.col(k) = window[k].p;
    ref.col(k) = truth.at(window[k].t).p;
  }
  out.span = (ref.col(n - 1) - ref.col(0)).norm();
  const Eigen::Matrix4d sim3 = Eigen::umeyama(est, ref, true);  // maps est onto the truth
  out.scale = 1.0 / std::cbrt(sim3.block<3, 3>(0, 0).determinant());
  return out;
}

double gravityErrorDeg(const std::vector<TimedPose>& window, const sim::Trajectory& truth) {
  const Eigen::Vector3d up_est = window.front().q.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true = truth.at(window.front().t).q.conjugate() * Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp(up_est.dot(up_true), -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace init_sim
}  // namespace e2vins
