#include "e2vins/feature_tracker/affine_refinement.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace e2vins {
namespace {

// Bilinear sample of an 8-bit image; the caller keeps (x, y) inside
// [0, cols - 1) x [0, rows - 1).
inline float bilinear(const cv::Mat& img, float x, float y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float ax = x - x0, ay = y - y0;
  const uint8_t* r0 = img.ptr<uint8_t>(y0) + x0;
  const uint8_t* r1 = img.ptr<uint8_t>(y0 + 1) + x0;
  const float top = r0[0] + ax * (static_cast<float>(r0[1]) - r0[0]);
  const float bottom = r1[0] + ax * (static_cast<float>(r1[1]) - r1[0]);
  return top + ay * (bottom - top);
}

// True when the affine image of the patch square [-h, h]^2 (its corners
// suffice) stays `margin` pixels inside the image.
bool patchInside(const cv::Mat& img, const Eigen::Matrix2f& a, const Eigen::Vector2f& t, int h, float margin) {
  for (int sy : {-1, 1}) {
    for (int sx : {-1, 1}) {
      const Eigen::Vector2f p = t + a * Eigen::Vector2f(sx * h, sy * h);
      if (!(p.x() >= margin && p.y() >= margin && p.x() < img.cols - 1 - margin && p.y() < img.rows - 1 - margin))
        return false;
    }
  }
  return true;
}

using Vector7 = Eigen::Matrix<double, 7, 1>;
using Matrix7 = Eigen::Matrix<double, 7, 7>;

}  // namespace

// Inverse compositional Gauss-Newton: the Jacobian and Hessian come from the
// template once, each alignment only resamples the new image. Parameters:
// the 2x2 deformation, the translation, a brightness offset.
bool AffineTemplate::build(const cv::Mat& image, const cv::Point2f& point, const AffineRefinementParams& params) {
  CV_Assert(image.type() == CV_8UC1);
  valid_ = false;
  const int h = params.half_window;
  if (!patchInside(image, Eigen::Matrix2f::Identity(), Eigen::Vector2f(point.x, point.y), h, 1.0f)) return false;
  const int side = 2 * h + 1;
  half_window_ = h;
  intensity_.resize(side * side);
  jacobian_.resize(side * side);
  Matrix7 hessian = Matrix7::Zero();
  for (int dy = -h, k = 0; dy <= h; ++dy) {
    for (int dx = -h; dx <= h; ++dx, ++k) {
      const float x = point.x + dx, y = point.y + dy;
      intensity_[k] = bilinear(image, x, y);
      const double gx = 0.5 * (bilinear(image, x + 1, y) - bilinear(image, x - 1, y));
      const double gy = 0.5 * (bilinear(image, x, y + 1) - bilinear(image, x, y - 1));
      jacobian_[k] << gx * dx, gx * dy, gy * dx, gy * dy, gx, gy, 1.0;
      hessian.selfadjointView<Eigen::Lower>().rankUpdate(jacobian_[k]);
    }
  }
  hessian = hessian.selfadjointView<Eigen::Lower>();
  // Without texture in both directions the translation is not determined.
  const Eigen::Matrix2d translation_block = hessian.block<2, 2>(4, 4);
  if (translation_block.determinant() < 1e-6 * translation_block.trace() * translation_block.trace() + 1e-9)
    return false;
  const Eigen::LDLT<Matrix7> solver(hessian);
  if (solver.info() != Eigen::Success || !solver.isPositive()) return false;
  hessian_inverse_ = solver.solve(Matrix7::Identity());
  if (!hessian_inverse_.allFinite()) return false;
  valid_ = true;
  return true;
}

bool AffineTemplate::align(const cv::Mat& next, cv::Point2f* point, Eigen::Matrix2f* warp,
                           const AffineRefinementParams& params) const {
  CV_Assert(next.type() == CV_8UC1);
  if (!valid_) return false;
  const int h = half_window_;
  const Eigen::Vector2f start(point->x, point->y);
  const Eigen::Matrix2f start_warp = *warp;
  Eigen::Matrix2f a = start_warp;
  Eigen::Vector2f t = start;
  double bias = 0.0;
  bool converged = false;
  for (int iteration = 0; iteration < params.max_iterations; ++iteration) {
    if (!patchInside(next, a, t, h, 0.0f)) return false;
    Vector7 rhs = Vector7::Zero();
    for (int dy = -h, k = 0; dy <= h; ++dy) {
      for (int dx = -h; dx <= h; ++dx, ++k) {
        const Eigen::Vector2f p = t + a * Eigen::Vector2f(dx, dy);
        rhs += jacobian_[k] * (bilinear(next, p.x(), p.y()) - intensity_[k] - bias);
      }
    }
    const Vector7 delta = hessian_inverse_ * rhs;
    Eigen::Matrix2f step_a;
    step_a << 1.0f + static_cast<float>(delta(0)), static_cast<float>(delta(1)), static_cast<float>(delta(2)),
        1.0f + static_cast<float>(delta(3));
    if (std::abs(step_a.determinant()) < 1e-3f) return false;
    // Compose with the inverse of the step (the step was fitted on the template side).
    a = a * step_a.inverse();
    const Eigen::Vector2f step_t = a * Eigen::Vector2f(static_cast<float>(delta(4)), static_cast<float>(delta(5)));
    t -= step_t;
    bias += delta(6);
    if (step_t.norm() < params.converged_step) {
      converged = true;
      break;
    }
  }
  if (!converged) return false;
  if ((t - start).norm() > params.max_shift) return false;
  if ((a - start_warp).cwiseAbs().maxCoeff() > params.max_deformation) return false;
  if (!patchInside(next, a, t, h, 0.0f)) return false;
  *point = cv::Point2f(t.x(), t.y());
  *warp = a;
  return true;
}

bool refineAffine(const cv::Mat& prev, const cv::Mat& next, const cv::Point2f& anchor, cv::Point2f* point,
                  const AffineRefinementParams& params) {
  AffineTemplate patch;
  if (!patch.build(prev, anchor, params)) return false;
  Eigen::Matrix2f warp = Eigen::Matrix2f::Identity();
  return patch.align(next, point, &warp, params);
}

}  // namespace e2vins
