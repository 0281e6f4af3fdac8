// Sub-pixel refinement of a KLT match with an affine patch model.
//
// Pyramidal KLT fits a pure translation. When the camera moves towards a
// surface its image patch also grows (a few percent per frame), and the best
// translation of a growing patch is pulled towards its strongest gradients
// instead of staying on the point: frame after frame the track creeps away
// from the surface point it started on. Fitting the patch deformation as
// well (an affine warp plus a brightness offset) removes that bias.
//
// Matching frame to frame still adds each frame's noise to the track (a
// random walk). Matching against the patch the track started with, carrying
// the accumulated warp along, does not: the tracker keeps an AffineTemplate
// per track and re-anchors it only when the warp has grown too far.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace e2vins {

struct AffineRefinementParams {
  int half_window = 7;            // patch of (2 h + 1)^2 pixels around the point
  int max_iterations = 10;
  double converged_step = 0.005;  // px: stop when the translation moves less
  double max_shift = 1.0;         // px from the KLT position: further means the fit ran away
  double max_deformation = 0.25;  // largest |entry| of (A - A_start): beyond that it is no longer one surface
};

// A patch of an 8-bit image around a sub-pixel point, sampled once, with
// what Gauss-Newton needs of it (intensities, Jacobian, factorized Hessian).
class AffineTemplate {
 public:
  // False when the patch is not inside the image or has no texture in
  // both directions (then the template stays invalid).
  bool build(const cv::Mat& image, const cv::Point2f& point, const AffineRefinementParams& params);
  bool valid() const { return valid_; }

  // Refines `*point` in `next` (initial guess: the KLT position) together
  // with `*warp`, the 2x2 map from template offsets to image offsets
  // (identity for a template from the previous frame). Returns false,
  // leaving both unchanged, when the patch leaves the image, the fit does
  // not converge or it leaves the bounds of `params`.
  bool align(const cv::Mat& next, cv::Point2f* point, Eigen::Matrix2f* warp,
             const AffineRefinementParams& params) const;

 private:
  bool valid_ = false;
  int half_window_ = 0;
  std::vector<float> intensity_;
  std::vector<Eigen::Matrix<double, 7, 1>> jacobian_;
  Eigen::Matrix<double, 7, 7> hessian_inverse_;
};

// Frame to frame: the template is the patch around `anchor` in `prev`.
bool refineAffine(const cv::Mat& prev, const cv::Mat& next, const cv::Point2f& anchor, cv::Point2f* point,
                  const AffineRefinementParams& params = AffineRefinementParams());

}  // namespace e2vins
