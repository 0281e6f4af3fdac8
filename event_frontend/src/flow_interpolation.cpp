#include "e2vins/event_frontend/flow_interpolation.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core/hal/intrin.hpp>

namespace e2vins {
namespace {

// Bilinear sample of a frame padded by one replicated column and row (so
// the right and lower taps always exist), at (x, y) clamped to the frame.
inline float sampleBilinear(const float* padded, int stride, float x, float y, float x_max, float y_max) {
  x = std::min(std::max(x, 0.0f), x_max);
  y = std::min(std::max(y, 0.0f), y_max);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = x - x0, fy = y - y0;
  const float* r0 = padded + static_cast<ptrdiff_t>(y0) * stride + x0;
  const float* r1 = r0 + stride;
  const float top = r0[0] + fx * (r0[1] - r0[0]);
  const float bottom = r1[0] + fx * (r1[1] - r1[0]);
  return top + fy * (bottom - top);
}

#if CV_SIMD128
// The same for four pixels at once (the warp is most of the converter's time).
inline cv::v_float32x4 sampleBilinear4(const float* padded, int stride, cv::v_float32x4 x, cv::v_float32x4 y,
                                       const cv::v_float32x4& x_max, const cv::v_float32x4& y_max) {
  const cv::v_float32x4 zero = cv::v_setzero_f32();
  x = cv::v_min(cv::v_max(x, zero), x_max);
  y = cv::v_min(cv::v_max(y, zero), y_max);
  const cv::v_int32x4 xi = cv::v_trunc(x), yi = cv::v_trunc(y);
  const cv::v_float32x4 fx = x - cv::v_cvt_f32(xi), fy = y - cv::v_cvt_f32(yi);
  int CV_DECL_ALIGNED(16) index[4];
  cv::v_store_aligned(index, yi * cv::v_setall_s32(stride) + xi);
  const cv::v_float32x4 a = cv::v_lut(padded, index), b = cv::v_lut(padded + 1, index);
  const cv::v_float32x4 c = cv::v_lut(padded + stride, index), d = cv::v_lut(padded + stride + 1, index);
  const cv::v_float32x4 top = a + fx * (b - a), bottom = c + fx * (d - c);
  return top + fy * (bottom - top);
}
#endif

}  // namespace

// The ultrafast preset: coarse-to-fine patch flow that follows tens of
// pixels per frame and costs a few ms at 752x480; its errors only blur the
// intermediate frames locally, which the blend of both ends absorbs.
FlowInterpolator::FlowInterpolator() : dis_(cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_ULTRAFAST)) {}

void FlowInterpolator::setInterval(const cv::Mat& grey0, const cv::Mat& log0, const cv::Mat& grey1,
                                   const cv::Mat& log1) {
  CV_Assert(grey0.type() == CV_8UC1 && grey1.type() == CV_8UC1 && log0.type() == CV_32FC1 &&
            log1.type() == CV_32FC1 && grey0.size() == grey1.size() && log0.size() == grey0.size() &&
            log1.size() == grey0.size());
  flow_ = cv::Mat::zeros(grey0.size(), CV_32FC2);
  // DIS needs some room for its patches; smaller frames (and a failing
  // estimate) keep zero flow, i.e. per-pixel straight lines.
  if (grey0.cols >= kMinFlowSide && grey0.rows >= kMinFlowSide) {
    try {
      dis_->calc(grey0, grey1, flow_);
    } catch (const cv::Exception&) {
      flow_ = cv::Mat::zeros(grey0.size(), CV_32FC2);
    }
    // A NaN would index outside the frame in the warp.
    cv::Mat components = flow_.reshape(1);
    cv::patchNaNs(components, 0.0);
  }
  cv::copyMakeBorder(log0, padded0_, 0, 1, 0, 1, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(log1, padded1_, 0, 1, 0, 1, cv::BORDER_REPLICATE);
}

void FlowInterpolator::at(double a, const cv::Rect& region, cv::Mat* log_intensity) const {
  CV_Assert(!flow_.empty() && (region & cv::Rect(0, 0, flow_.cols, flow_.rows)) == region);
  log_intensity->create(region.size(), CV_32FC1);
  const float fa = static_cast<float>(a), fb = static_cast<float>(1.0 - a);
  const float* p0 = padded0_.ptr<float>();
  const float* p1 = padded1_.ptr<float>();
  const int stride = static_cast<int>(padded0_.step1());
  const float x_max = static_cast<float>(flow_.cols - 1), y_max = static_cast<float>(flow_.rows - 1);
  const int x_end = region.x + region.width;
  for (int y = region.y; y < region.y + region.height; ++y) {
    // The flow at x stands in for the flow through x at time a (smooth flow).
    const float* f = flow_.ptr<float>(y);
    float* out = log_intensity->ptr<float>(y - region.y) - region.x;
    const float fy = static_cast<float>(y);
    int x = region.x;
#if CV_SIMD128
    const cv::v_float32x4 va = cv::v_setall_f32(fa), vb = cv::v_setall_f32(fb), vy = cv::v_setall_f32(fy);
    const cv::v_float32x4 vx_max = cv::v_setall_f32(x_max), vy_max = cv::v_setall_f32(y_max);
    for (; x + 4 <= x_end; x += 4) {
      cv::v_float32x4 u, v;
      cv::v_load_deinterleave(f + 2 * x, u, v);
      const cv::v_float32x4 vx(static_cast<float>(x), x + 1.0f, x + 2.0f, x + 3.0f);
      const cv::v_float32x4 from0 = sampleBilinear4(p0, stride, vx - va * u, vy - va * v, vx_max, vy_max);
      const cv::v_float32x4 from1 = sampleBilinear4(p1, stride, vx + vb * u, vy + vb * v, vx_max, vy_max);
      cv::v_store(out + x, vb * from0 + va * from1);
    }
#endif
    for (; x < x_end; ++x) {
      const float u = f[2 * x], v = f[2 * x + 1], fx = static_cast<float>(x);
      const float from0 = sampleBilinear(p0, stride, fx - fa * u, fy - fa * v, x_max, y_max);
      const float from1 = sampleBilinear(p1, stride, fx + fb * u, fy + fb * v, x_max, y_max);
      out[x] = fb * from0 + fa * from1;
    }
  }
}

double FlowInterpolator::flowQuantile(double fraction, const cv::Rect& region) const {
  if (flow_.empty()) return 0.0;
  const cv::Rect r = region & cv::Rect(0, 0, flow_.cols, flow_.rows);
  if (r.empty()) return 0.0;
  // Every other pixel each way is plenty for a quantile of a smooth field.
  std::vector<float> lengths;
  lengths.reserve(static_cast<size_t>(r.height / 2 + 1) * (r.width / 2 + 1));
  for (int y = r.y; y < r.y + r.height; y += 2) {
    const cv::Vec2f* f = flow_.ptr<cv::Vec2f>(y);
    for (int x = r.x; x < r.x + r.width; x += 2) lengths.push_back(std::hypot(f[x][0], f[x][1]));
  }
  const size_t k = std::min(lengths.size() - 1,
                            static_cast<size_t>(std::clamp(fraction, 0.0, 1.0) * (lengths.size() - 1)));
  std::nth_element(lengths.begin(), lengths.begin() + k, lengths.end());
  const float q = lengths[k];
  return std::isfinite(q) ? q : 0.0;
}

}  // namespace e2vins
