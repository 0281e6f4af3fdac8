#include "e2vins/event_frontend/ego_displacement.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace e2vins {

cv::Mat egoDisplacement(const CameraModel& camera, const std::vector<CameraMotionBin>& bins,
                        const cv::Mat& inverse_depth, float constant_inverse_depth, int cell) {
  if (bins.empty()) return cv::Mat();
  cell = std::max(1, cell);
  const int w = camera.width(), h = camera.height();
  const int gw = (w + cell - 1) / cell, gh = (h + cell - 1) / cell;
  const CameraMotionBin& oldest = bins.front();
  const Eigen::Matrix3d R = oldest.R.cast<double>();
  const Eigen::Vector3d c = oldest.c.cast<double>();
  cv::Mat grid(gh, gw, CV_32F, cv::Scalar(0.0f));
  for (int gy = 0; gy < gh; ++gy) {
    for (int gx = 0; gx < gw; ++gx) {
      const int u = std::min(w - 1, gx * cell + cell / 2), v = std::min(h - 1, gy * cell + cell / 2);
      const Eigen::Vector3d f = camera.lift(Eigen::Vector2d(u, v));
      if (!f.allFinite()) continue;
      const double rho = inverse_depth.empty() ? constant_inverse_depth : inverse_depth.at<float>(v, u);
      Eigen::Vector2d moved;
      if (!camera.project(R * f + rho * c, &moved)) continue;
      const double d = (moved - Eigen::Vector2d(u, v)).norm();
      grid.at<float>(gy, gx) = std::isfinite(d) ? static_cast<float>(d) : 0.0f;
    }
  }
  cv::Mat full;
  cv::resize(grid, full, cv::Size(gw * cell, gh * cell), 0, 0, cv::INTER_LINEAR);
  return full(cv::Rect(0, 0, w, h)).clone();
}

}  // namespace e2vins
