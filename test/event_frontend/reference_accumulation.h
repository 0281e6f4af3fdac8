// The motion compensation loop as it was before the blocked, prefetching one,
// kept for the pinhole model as the reference the optimized
// MotionCompensator must match bit for bit (test) and be timed against
// (benchmark): one event at a time, warp then vote.
#pragma once

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

#include "e2vins/common/camera_model.h"
#include "e2vins/event_frontend/event_buffer.h"
#include "e2vins/event_frontend/motion_compensation.h"

namespace e2vins {
namespace test {

class ReferenceAccumulator {
 public:
  explicit ReferenceAccumulator(const PinholeCamera& camera)
      : params_(camera.params()), width_(camera.width()), height_(camera.height()) {
    bearings_.resize(2 * static_cast<size_t>(width_) * height_);
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        Eigen::Vector3d f = camera.lift(Eigen::Vector2d(x, y));
        if (!f.allFinite() || f.squaredNorm() < 1e-12) f.setConstant(std::nan(""));
        const size_t i = static_cast<size_t>(y) * width_ + x;
        bearings_[2 * i] = static_cast<float>(f.x());
        bearings_[2 * i + 1] = static_cast<float>(f.y());
      }
  }

  // Same contract as MotionCompensator::accumulate for a pinhole camera
  // (whose bearings all have z = 1).
  size_t accumulate(const EventSpan& events, double t_begin, double t_end,
                    const std::vector<CameraMotionBin>& bins, const cv::Mat& inverse_depth,
                    float constant_inverse_depth, cv::Mat* count, cv::Mat* time_sum) const {
    const double window = t_end - t_begin;
    cv::Mat acc = cv::Mat::zeros(height_, width_, CV_32FC2);
    size_t landed = 0;
    if (!events.empty() && window > 0.0) {
      const std::vector<CameraMotionBin> identity(1);
      const std::vector<CameraMotionBin>& use = bins.empty() ? identity : bins;
      const float* depth = inverse_depth.empty() ? nullptr : inverse_depth.ptr<float>();
      landed = warpAndVote(events, t_begin, window, use, depth, constant_inverse_depth, acc.ptr<float>());
    }
    cv::Mat planes[2];
    cv::split(acc, planes);
    *count = planes[0];
    *time_sum = planes[1];
    return landed;
  }

 private:
  bool project(float X, float Y, float Z, float* u, float* v) const {
    const float fx = params_.fx, fy = params_.fy, cx = params_.cx, cy = params_.cy;
    const float k1 = params_.k1, k2 = params_.k2, p1 = params_.p1, p2 = params_.p2;
    if (!(Z > 1e-6f)) return false;
    const float iz = 1.0f / Z;
    const float x = X * iz, y = Y * iz;
    const float x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
    const float radial = 1.0f + r2 * (k1 + k2 * r2);
    const float xd = x * radial + 2.0f * p1 * xy + p2 * (r2 + 2.0f * x2);
    const float yd = y * radial + p1 * (r2 + 2.0f * y2) + 2.0f * p2 * xy;
    *u = fx * xd + cx;
    *v = fy * yd + cy;
    return true;
  }

  void vote(float u, float v, float s, float* acc) const {
    const int x0 = static_cast<int>(u + 1.0f) - 1, y0 = static_cast<int>(v + 1.0f) - 1;
    const float ax = u - x0, ay = v - y0;
    const int xs[4] = {x0, x0 + 1, x0, x0 + 1};
    const int ys[4] = {y0, y0, y0 + 1, y0 + 1};
    const float ws[4] = {(1.0f - ax) * (1.0f - ay), ax * (1.0f - ay), (1.0f - ax) * ay, ax * ay};
    for (int k = 0; k < 4; ++k) {
      if (xs[k] < 0 || ys[k] < 0 || xs[k] >= width_ || ys[k] >= height_) continue;
      float* p = acc + 2 * (ys[k] * width_ + xs[k]);
      p[0] += ws[k];
      p[1] += ws[k] * s;
    }
  }

  size_t warpAndVote(const EventSpan& events, double t_begin, double window,
                     const std::vector<CameraMotionBin>& bins, const float* inverse_depth,
                     float constant_inverse_depth, float* acc) const {
    const int nbins = static_cast<int>(bins.size());
    const double inv_bin = nbins / window;
    const double inv_window = 1.0 / window;
    size_t landed = 0;
    for (const Event& e : events) {
      if (e.x >= width_ || e.y >= height_) continue;
      const int pixel = e.y * width_ + e.x;
      const float* f = bearings_.data() + 2 * pixel;
      if (std::isnan(f[0])) continue;
      int b = static_cast<int>((e.t - t_begin) * inv_bin);
      b = b < 0 ? 0 : (b >= nbins ? nbins - 1 : b);
      const CameraMotionBin& m = bins[b];
      const float rho = inverse_depth ? inverse_depth[pixel] : constant_inverse_depth;
      const float X = m.R(0, 0) * f[0] + m.R(0, 1) * f[1] + m.R(0, 2) + rho * m.c.x();
      const float Y = m.R(1, 0) * f[0] + m.R(1, 1) * f[1] + m.R(1, 2) + rho * m.c.y();
      const float Z = m.R(2, 0) * f[0] + m.R(2, 1) * f[1] + m.R(2, 2) + rho * m.c.z();
      float u, v;
      if (!project(X, Y, Z, &u, &v)) continue;
      if (!(u > -1.0f && v > -1.0f && u < width_ && v < height_)) continue;
      vote(u, v, static_cast<float>((e.t - t_begin) * inv_window), acc);
      ++landed;
    }
    return landed;
  }

  PinholeCamera::Params params_;
  int width_, height_;
  std::vector<float> bearings_;
};

}  // namespace test
}  // namespace e2vins
