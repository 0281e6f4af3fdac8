#include "window_metrics.h"

#include <algorithm>
#include <cmath>

#include "e2vins/common/trajectory_alignment.h"

namespace e2vins {
namespace init_sim {

WindowScale windowScale(const std::vector<TimedPose>& window, const sim::Trajectory& truth) {
  WindowScale out;
  const int n = static_cast<int>(window.size());
  if (n < 3) return out;
  std::vector<Eigen::Vector3d> est, ref;
  for (const TimedPose& pose : window) {
    est.push_back(pose.p);
    ref.push_back(truth.at(pose.t).p);
  }
  out.span = (ref.back() - ref.front()).norm();
  out.scale = 1.0 / alignPositions(est, ref, AlignmentKind::kSimilarity).scale;  // est onto the truth
  return out;
}

double gravityErrorDeg(const std::vector<TimedPose>& window, const sim::Trajectory& truth) {
  const Eigen::Vector3d up_est = window.front().q.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true = truth.at(window.front().t).q.conjugate() * Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp(up_est.dot(up_true), -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace init_sim
}  // namespace e2vins
