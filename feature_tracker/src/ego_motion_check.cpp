#include "e2vins/feature_tracker/ego_motion_check.h"

#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace e2vins {
namespace {

struct Ray {
  Eigen::Vector3d rotated_prev;  // earlier bearing in the later camera frame
  Eigen::Vector3d cur;
  Eigen::Vector3d normal;        // rotated_prev x cur: perpendicular to the translation
  bool informative = false;
};

// Distance (normalized units) of the later observation from the epipolar
// line of translation t.
double epipolarDistance(const Ray& r, const Eigen::Vector3d& t) {
  const Eigen::Vector3d line = t.cross(r.rotated_prev);
  const double norm = line.head<2>().norm();
  return norm > 0 ? std::abs(r.cur.dot(line)) / norm : 0.0;
}

// Depth of the point along the later bearing for translation t (x_cur = R x_prev + t):
// positive in front of the camera.
double depthAlongCur(const Ray& r, const Eigen::Vector3d& t) {
  const Eigen::Vector3d cur_x_prev = r.cur.cross(r.rotated_prev);
  const double d = cur_x_prev.squaredNorm();
  return d > 0 ? t.cross(r.rotated_prev).dot(cur_x_prev) / d : 0.0;
}

}  // namespace

std::vector<EgoMotionVerdict> checkEgoMotion(const std::vector<Eigen::Vector2d>& prev,
                                             const std::vector<Eigen::Vector2d>& cur,
                                             const Eigen::Matrix3d& R_cur_prev,
                                             const EgoMotionCheckOptions& options,
                                             Eigen::Vector3d* translation) {
  const size_t n = std::min(prev.size(), cur.size());
  std::vector<EgoMotionVerdict> verdict(n, EgoMotionVerdict::kUndecided);
  const double threshold = options.threshold_px / options.focal;
  const double min_parallax = options.min_parallax_px / options.focal;
  std::vector<Ray> rays(n);
  std::vector<int> informative;
  for (size_t i = 0; i < n; ++i) {
    Ray& r = rays[i];
    r.rotated_prev = R_cur_prev * Eigen::Vector3d(prev[i].x(), prev[i].y(), 1.0);
    r.cur = Eigen::Vector3d(cur[i].x(), cur[i].y(), 1.0);
    r.normal = r.rotated_prev.cross(r.cur);
    if (r.rotated_prev.z() <= 1e-6 || !r.normal.allFinite()) continue;
    const Eigen::Vector2d moved = r.cur.head<2>() - r.rotated_prev.head<2>() / r.rotated_prev.z();
    r.informative = moved.norm() >= min_parallax;
    if (r.informative) informative.push_back(static_cast<int>(i));
  }
  if (static_cast<int>(informative.size()) < options.min_informative) return verdict;

  // RANSAC: two tracks give the translation direction (both normals are
  // perpendicular to it); its sign is the one that puts more points in front.
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<size_t> pick(0, informative.size() - 1);
  Eigen::Vector3d best_t = Eigen::Vector3d::Zero();
  int best_count = -1;
  for (int it = 0; it < options.iterations; ++it) {
    const Ray& a = rays[informative[pick(rng)]];
    const Ray& b = rays[informative[pick(rng)]];
    Eigen::Vector3d t = a.normal.cross(b.normal);
    if (!(t.norm() > 1e-12)) continue;
    t.normalize();
    int front = 0, back = 0;
    for (int i : informative) {
      if (epipolarDistance(rays[i], t) > threshold) continue;
      (depthAlongCur(rays[i], t) > 0 ? front : back)++;
    }
    if (back > front) t = -t;
    const int count = std::max(front, back);
    if (count > best_count) {
      best_count = count;
      best_t = t;
    }
  }
  if (best_count < options.min_informative / 2) return verdict;

  // Refit on the inliers: the direction most perpendicular to their normals.
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (int i : informative) {
    if (epipolarDistance(rays[i], best_t) > threshold || depthAlongCur(rays[i], best_t) <= 0) continue;
    const Eigen::Vector3d m = rays[i].normal.normalized();
    scatter += m * m.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Eigen::Vector3d t = eig.eigenvectors().col(0);
  if (t.dot(best_t) < 0) t = -t;

  for (size_t i = 0; i < n; ++i) {
    if (!rays[i].informative) continue;
    const bool consistent = epipolarDistance(rays[i], t) <= threshold && depthAlongCur(rays[i], t) > 0;
    verdict[i] = consistent ? EgoMotionVerdict::kConsistent : EgoMotionVerdict::kInconsistent;
  }
  if (translation) *translation = t;
  return verdict;
}

}  // namespace e2vins
