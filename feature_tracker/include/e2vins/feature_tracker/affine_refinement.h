// Sub-pixel refinement of a KLT match with an affine patch model.
//
// Pyramidal KLT fits a pure translation. When the camera moves towards a
// surface its image patch also grows (a few percent per frame), and the best
// translation of a growing patch is pulled towards its strongest gradients
// instead of staying on the point: frame after frame the track creeps away
// from the surface point it started on. Fitting the patch deformation as
// well (an affine warp plus a brightness offset) removes that bias, so what
// is left per frame is noise that does not add up in one direction.
#pragma once

#include <opencv2/core.hpp>

namespace e2vins {

struct AffineRefinementParams {
  int half_window = 7;          // patch of (2 h + 1)^2 pixels around the point
  int max_iterations = 10;
  double converged_step = 0.005;  // px: stop when the translation moves less
  double max_shift = 1.0;         // px from the KLT position: further means the fit ran away
  double max_deformation = 0.25;  // largest |entry| of (A - I): beyond that it is no longer one surface
};

// Refines `*point` (the KLT position in `next`) of the point `anchor` in
// `prev`; both images 8-bit single channel. Returns false, leaving `*point`
// unchanged, when the patch is not inside both images, the system is
// degenerate (no texture) or the fit leaves the bounds above.
bool refineAffine(const cv::Mat& prev, const cv::Mat& next, const cv::Point2f& anchor, cv::Point2f* point,
                  const AffineRefinementParams& params = AffineRefinementParams());

}  // namespace e2vins
