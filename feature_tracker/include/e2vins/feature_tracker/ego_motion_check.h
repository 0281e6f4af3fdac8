// Which tracks move with the camera's own motion, given the camera rotation
// between two frames (from the gyroscope): a static point's two bearings
// and the camera's translation are coplanar, so the epipolar line of every
// static track passes through one epipole. The translation direction is
// found by RANSAC over pairs of tracks (two unknowns once the rotation is
// known, so robust with movers on half the tracks); a track whose epipolar
// distance exceeds the threshold, or whose point would lie behind a camera,
// moves on its own. Tracks with almost no parallax after the rotation is
// removed say nothing either way.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace e2vins {

struct EgoMotionCheckOptions {
  double focal = 460.0;           // px per normalized unit, for the thresholds below
  double threshold_px = 1.5;      // epipolar distance of a static track
  double min_parallax_px = 1.5;   // below this, rotation-free motion says nothing
  int min_informative = 12;       // fewer tracks with parallax: everything undecided
  int iterations = 64;
  uint64_t seed = 1;
};

enum class EgoMotionVerdict : uint8_t { kUndecided, kConsistent, kInconsistent };

// prev, cur: normalized (z = 1) coordinates of the same tracks in the two
// frames; R_cur_prev maps vectors of the earlier camera frame into the later
// one. Returns one verdict per track; *translation (optional) gets the unit
// translation direction of the camera (later frame) when one was found.
std::vector<EgoMotionVerdict> checkEgoMotion(const std::vector<Eigen::Vector2d>& prev,
                                             const std::vector<Eigen::Vector2d>& cur,
                                             const Eigen::Matrix3d& R_cur_prev,
                                             const EgoMotionCheckOptions& options,
                                             Eigen::Vector3d* translation = nullptr);

}  // namespace e2vins
