// The one least-squares alignment of two position tracks (Umeyama 1991), for
// scoring an estimated trajectory against the truth: rotation + translation
// (VIO: yaw and origin are unobservable) or, with scale, a similarity
// (monocular without metric scale). Throws instead of returning a made-up
// transform when the points do not determine one.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace e2vins {

enum class AlignmentKind {
  kRigid,       // SE(3): rotation + translation, scale fixed at 1
  kSimilarity,  // Sim(3): rotation + translation + scale
};

// target ~ scale * rotation * source + translation.
struct TrajectoryAlignment {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;

  Eigen::Vector3d apply(const Eigen::Vector3d& source_point) const {
    return scale * (rotation * source_point) + translation;
  }
};

// The transform minimising sum |target_k - T(source_k)|^2 over the pairs
// (source[k], target[k]). Throws std::invalid_argument when the tracks
// differ in length, hold fewer than 3 points or a non-finite value, or when
// either is coincident or collinear (the rotation about the line is free).
TrajectoryAlignment alignPositions(const std::vector<Eigen::Vector3d>& source,
                                   const std::vector<Eigen::Vector3d>& target, AlignmentKind kind);

// RMSE of target_k - alignment.apply(source_k); the tracks must be as long.
double alignedPositionRmse(const TrajectoryAlignment& alignment, const std::vector<Eigen::Vector3d>& source,
                           const std::vector<Eigen::Vector3d>& target);

}  // namespace e2vins
