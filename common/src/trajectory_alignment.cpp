#include "e2vins/common/trajectory_alignment.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>
#include <Eigen/SVD>

namespace e2vins {
namespace {

// Below this ratio of the second to the largest singular value of the
// cross-covariance the points are taken as collinear: exact lines give
// ~1e-16, the straightest real trajectory stays many orders above.
constexpr double kCollinearRatio = 1e-12;

Eigen::Vector3d meanOf(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) sum += p;
  return sum / static_cast<double>(points.size());
}

void checkPairs(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target) {
  if (source.size() != target.size())
    throw std::invalid_argument("trajectory alignment: " + std::to_string(source.size()) + " source and " +
                                std::to_string(target.size()) + " target positions, want as many");
  if (source.size() < 3)
    throw std::invalid_argument("trajectory alignment: " + std::to_string(source.size()) +
                                " position pairs, want at least 3");
  for (size_t k = 0; k < source.size(); ++k)
    if (!source[k].allFinite() || !target[k].allFinite())
      throw std::invalid_argument("trajectory alignment: non-finite position at pair " + std::to_string(k));
}

}  // namespace

TrajectoryAlignment alignPositions(const std::vector<Eigen::Vector3d>& source,
                                   const std::vector<Eigen::Vector3d>& target, AlignmentKind kind) {
  checkPairs(source, target);
  const double n = static_cast<double>(source.size());
  const Eigen::Vector3d mean_source = meanOf(source);
  const Eigen::Vector3d mean_target = meanOf(target);
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
  double source_variance = 0.0;
  for (size_t k = 0; k < source.size(); ++k) {
    const Eigen::Vector3d s = source[k] - mean_source;
    cross += (target[k] - mean_target) * s.transpose();
    source_variance += s.squaredNorm();
  }
  cross /= n;
  source_variance /= n;

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& singular = svd.singularValues();
  if (!(singular(0) > 0.0) || singular(1) <= kCollinearRatio * singular(0))
    throw std::invalid_argument(
        "trajectory alignment: the positions are coincident or collinear, the rotation is undetermined");

  // A proper rotation, never a reflection.
  Eigen::Vector3d sign = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) sign(2) = -1.0;

  TrajectoryAlignment out;
  out.rotation = svd.matrixU() * sign.asDiagonal() * svd.matrixV().transpose();
  out.scale = kind == AlignmentKind::kSimilarity ? singular.dot(sign) / source_variance : 1.0;
  out.translation = mean_target - out.scale * (out.rotation * mean_source);
  return out;
}

double alignedPositionRmse(const TrajectoryAlignment& alignment, const std::vector<Eigen::Vector3d>& source,
                           const std::vector<Eigen::Vector3d>& target) {
  if (source.size() != target.size() || source.empty())
    throw std::invalid_argument("aligned RMSE: want two non-empty position tracks of the same length");
  double sum = 0.0;
  for (size_t k = 0; k < source.size(); ++k) sum += (target[k] - alignment.apply(source[k])).squaredNorm();
  return std::sqrt(sum / static_cast<double>(source.size()));
}

}  // namespace e2vins
