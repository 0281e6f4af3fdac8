#include "e2vins/event_frontend/motion_compensation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace e2vins {
namespace {

// Inline projections of the two calibrated models, in float, so the per-event
// loop has no virtual call. They follow CameraModel::project exactly (a test
// checks it); any other model goes through the virtual call.
struct PinholeProjector {
  float fx, fy, cx, cy, k1, k2, p1, p2;
  explicit PinholeProjector(const PinholeCamera::Params& p)
      : fx(p.fx), fy(p.fy), cx(p.cx), cy(p.cy), k1(p.k1), k2(p.k2), p1(p.p1), p2(p.p2) {}
  // Branch-free so the block loop below vectorizes: u, v are computed for
  // any Z and only mean something when the result is true.
  bool operator()(float X, float Y, float Z, float* u, float* v) const {
    const float iz = 1.0f / Z;
    const float x = X * iz, y = Y * iz;
    const float x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
    const float radial = 1.0f + r2 * (k1 + k2 * r2);
    const float xd = x * radial + 2.0f * p1 * xy + p2 * (r2 + 2.0f * x2);
    const float yd = y * radial + p1 * (r2 + 2.0f * y2) + 2.0f * p2 * xy;
    *u = fx * xd + cx;
    *v = fy * yd + cy;
    return Z > 1e-6f;
  }
};

struct KannalaBrandtProjector {
  float k2, k3, k4, k5, mu, mv, u0, v0;
  explicit KannalaBrandtProjector(const KannalaBrandtCamera::Params& p)
      : k2(p.k2), k3(p.k3), k4(p.k4), k5(p.k5), mu(p.mu), mv(p.mv), u0(p.u0), v0(p.v0) {}
  bool operator()(float X, float Y, float Z, float* u, float* v) const {
    const float r = std::sqrt(X * X + Y * Y);
    if (r < 1e-9f) {
      if (!(Z > 0.0f)) return false;
      *u = u0;
      *v = v0;
      return true;
    }
    const float theta = std::atan2(r, Z);
    const float t2 = theta * theta;
    const float theta_d = theta * (1.0f + t2 * (k2 + t2 * (k3 + t2 * (k4 + t2 * k5))));
    const float s = theta_d / r;
    *u = mu * s * X + u0;
    *v = mv * s * Y + v0;
    return true;
  }
};

struct GenericProjector {
  const CameraModel* camera;
  bool operator()(float X, float Y, float Z, float* u, float* v) const {
    Eigen::Vector2d px;
    if (!camera->project(Eigen::Vector3d(X, Y, Z), &px)) return false;
    *u = static_cast<float>(px.x());
    *v = static_cast<float>(px.y());
    return true;
  }
};

// Bilinear vote of weight 1 (count) and s (time) at (u, v) into an
// interleaved (count, time) accumulator: both land in one cache line.
// Requires u, v > -1.
__attribute__((always_inline)) inline void vote(float u, float v, float s, int width, int height, float* acc) {
  const int x0 = static_cast<int>(u + 1.0f) - 1, y0 = static_cast<int>(v + 1.0f) - 1;
  const float ax = u - x0, ay = v - y0;
  const float w00 = (1.0f - ax) * (1.0f - ay), w10 = ax * (1.0f - ay);
  const float w01 = (1.0f - ax) * ay, w11 = ax * ay;
  if (x0 >= 0 && y0 >= 0 && x0 + 1 < width && y0 + 1 < height) {
    float* p = acc + 2 * (y0 * width + x0);
    float* q = p + 2 * width;
    p[0] += w00;
    p[1] += w00 * s;
    p[2] += w10;
    p[3] += w10 * s;
    q[0] += w01;
    q[1] += w01 * s;
    q[2] += w11;
    q[3] += w11 * s;
    return;
  }
  const int xs[4] = {x0, x0 + 1, x0, x0 + 1};
  const int ys[4] = {y0, y0, y0 + 1, y0 + 1};
  const float ws[4] = {w00, w10, w01, w11};
  for (int k = 0; k < 4; ++k) {
    if (xs[k] < 0 || ys[k] < 0 || xs[k] >= width || ys[k] >= height) continue;
    float* p = acc + 2 * (ys[k] * width + xs[k]);
    p[0] += ws[k];
    p[1] += ws[k] * s;
  }
}

// Events are warped in blocks of up to this many that share a time bin:
// gathering their bearings (one event at a time), then their landing points
// with the bin's motion held in registers (no event depends on another, so
// for the pinhole model the compiler vectorizes it), then prefetching the
// accumulator lines they will vote into while the previous block votes. The
// votes stay in event order, so the float sums are those of one event at a
// time.
constexpr int kWarpBlock = 64;
// How many events ahead the bearing of an event is prefetched.
constexpr size_t kBearingLookahead = 32;

struct WarpBlock {
  float bearing_x[kWarpBlock] = {}, bearing_y[kWarpBlock] = {}, bearing_z[kWarpBlock] = {};
  float inverse_depth[kWarpBlock] = {}, time[kWarpBlock] = {};
  float u[kWarpBlock] = {}, v[kWarpBlock] = {};
  int lands[kWarpBlock] = {};
  int size = 0;
  int bin = 0;
};

// Fills *block from the events at *next on, stopping at kWarpBlock events or
// where the time bin changes; skips events off the sensor or without a
// bearing. Advances *next past what it took.
template <bool kPerPixelDepth, bool kUnitZ>
void gatherBlock(const EventSpan& events, size_t* next, const float* bearings, double t_begin,
                 double inv_bin, double inv_window, int nbins, const float* inverse_depth,
                 float constant_inverse_depth, int width, int height, WarpBlock* block) {
  constexpr int kStride = kUnitZ ? 2 : 3;
  const Event* const data = events.data;
  const size_t count = events.size;
  size_t i = *next;
  int n = 0;
  int bin = -1;
  for (; i < count && n < kWarpBlock; ++i) {
    if (i + kBearingLookahead < count) {
      const Event& ahead = data[i + kBearingLookahead];
      if (ahead.x < width && ahead.y < height)
        __builtin_prefetch(bearings + kStride * (ahead.y * width + ahead.x));
    }
    const Event& e = data[i];
    if (e.x >= width || e.y >= height) continue;
    const int pixel = e.y * width + e.x;
    const float* f = bearings + kStride * pixel;
    if (std::isnan(f[0])) continue;
    int b = static_cast<int>((e.t - t_begin) * inv_bin);
    b = b < 0 ? 0 : (b >= nbins ? nbins - 1 : b);
    if (bin < 0)
      bin = b;
    else if (b != bin)
      break;  // this event starts the next block
    block->bearing_x[n] = f[0];
    block->bearing_y[n] = f[1];
    if (!kUnitZ) block->bearing_z[n] = f[2];
    block->inverse_depth[n] = kPerPixelDepth ? inverse_depth[pixel] : constant_inverse_depth;
    block->time[n] = static_cast<float>((e.t - t_begin) * inv_window);
    ++n;
  }
  *next = i;
  block->size = n;
  block->bin = bin < 0 ? 0 : bin;
}

// Landing points of a whole block (all kWarpBlock lanes: a fixed trip count
// vectorizes without a remainder loop; lanes past size are ignored).
template <typename Projector, bool kUnitZ>
void landBlock(const Projector& project, const CameraMotionBin& m, int width, int height,
               WarpBlock* block) {
  const float r00 = m.R(0, 0), r01 = m.R(0, 1), r02 = m.R(0, 2);
  const float r10 = m.R(1, 0), r11 = m.R(1, 1), r12 = m.R(1, 2);
  const float r20 = m.R(2, 0), r21 = m.R(2, 1), r22 = m.R(2, 2);
  const float cx = m.c.x(), cy = m.c.y(), cz = m.c.z();
  const float w = static_cast<float>(width), h = static_cast<float>(height);
  for (int k = 0; k < kWarpBlock; ++k) {
    const float fx = block->bearing_x[k], fy = block->bearing_y[k];
    const float fz = kUnitZ ? 1.0f : block->bearing_z[k];
    const float rho = block->inverse_depth[k];
    const float X = r00 * fx + r01 * fy + r02 * fz + rho * cx;
    const float Y = r10 * fx + r11 * fy + r12 * fz + rho * cy;
    const float Z = r20 * fx + r21 * fy + r22 * fz + rho * cz;
    float u = 0.0f, v = 0.0f;
    const bool in_front = project(X, Y, Z, &u, &v);
    block->lands[k] = in_front & (u > -1.0f) & (v > -1.0f) & (u < w) & (v < h);
    block->u[k] = u;
    block->v[k] = v;
  }
}

// A prefetch the optimizer keeps: it drops a loop of __builtin_prefetch
// alone as having no effect.
inline void prefetchLine(const float* p) {
#if defined(__x86_64__) || defined(__i386__)
  asm volatile("prefetcht0 %0" : : "m"(*p));
#else
  __builtin_prefetch(p);
#endif
}

void prefetchVotes(const WarpBlock& block, int width, int height, const float* acc) {
  for (int k = 0; k < block.size; ++k) {
    if (!block.lands[k]) continue;
    // u, v > -1: the vote's top-left pixel is at least -1; its lines start
    // at the clamped pixel, in its row and the next.
    const int x0 = std::max(0, static_cast<int>(block.u[k] + 1.0f) - 1);
    const int y0 = std::max(0, static_cast<int>(block.v[k] + 1.0f) - 1);
    const float* line = acc + 2 * (y0 * width + x0);
    prefetchLine(line);
    if (y0 + 1 < height) prefetchLine(line + 2 * width);
  }
}

size_t voteBlock(const WarpBlock& block, int width, int height, float* acc) {
  size_t landed = 0;
  for (int k = 0; k < block.size; ++k) {
    if (!block.lands[k]) continue;
    vote(block.u[k], block.v[k], block.time[k], width, height, acc);
    ++landed;
  }
  return landed;
}

// bearings: 2 floats per pixel (x, y with z = 1) when kUnitZ, else 3.
template <typename Projector, bool kPerPixelDepth, bool kUnitZ>
size_t warpAndVote(const Projector& project, const float* bearings, const EventSpan& events,
                   double t_begin, double window, const std::vector<CameraMotionBin>& bins,
                   const float* inverse_depth, float constant_inverse_depth, int width,
                   int height, float* acc) {
  const int nbins = static_cast<int>(bins.size());
  const double inv_bin = nbins / window;
  const double inv_window = 1.0 / window;
  WarpBlock blocks[2];
  WarpBlock* current = &blocks[0];
  WarpBlock* previous = &blocks[1];
  size_t landed = 0;
  size_t next = 0;
  while (next < events.size) {
    gatherBlock<kPerPixelDepth, kUnitZ>(events, &next, bearings, t_begin, inv_bin, inv_window, nbins,
                                        inverse_depth, constant_inverse_depth, width, height, current);
    landBlock<Projector, kUnitZ>(project, bins[current->bin], width, height, current);
    prefetchVotes(*current, width, height, acc);
    landed += voteBlock(*previous, width, height, acc);
    std::swap(current, previous);
  }
  landed += voteBlock(*previous, width, height, acc);
  return landed;
}

template <typename Projector, bool kUnitZ>
size_t dispatchDepth(const Projector& project, const float* bearings, const EventSpan& events,
                     double t_begin, double window, const std::vector<CameraMotionBin>& bins,
                     const cv::Mat& inverse_depth, float constant_inverse_depth, int width,
                     int height, float* acc) {
  if (!inverse_depth.empty())
    return warpAndVote<Projector, true, kUnitZ>(project, bearings, events, t_begin, window, bins,
                                                inverse_depth.ptr<float>(), 0.0f, width, height,
                                                acc);
  return warpAndVote<Projector, false, kUnitZ>(project, bearings, events, t_begin, window, bins,
                                               nullptr, constant_inverse_depth, width, height,
                                               acc);
}

template <typename Projector>
size_t dispatch(const Projector& project, bool unit_z, const float* bearings,
                const EventSpan& events, double t_begin, double window,
                const std::vector<CameraMotionBin>& bins, const cv::Mat& inverse_depth,
                float constant_inverse_depth, int width, int height, float* acc) {
  if (unit_z)
    return dispatchDepth<Projector, true>(project, bearings, events, t_begin, window, bins,
                                          inverse_depth, constant_inverse_depth, width, height,
                                          acc);
  return dispatchDepth<Projector, false>(project, bearings, events, t_begin, window, bins,
                                         inverse_depth, constant_inverse_depth, width, height, acc);
}

}  // namespace

std::vector<CameraMotionBin> cameraMotionBins(const std::vector<Eigen::Matrix3d>& body_rotations,
                                              const Eigen::Matrix4d& body_T_cam,
                                              const Eigen::Vector3d* body_velocity,
                                              double t_begin, double t_end) {
  const Eigen::Matrix3d R_bc = body_T_cam.topLeftCorner<3, 3>();
  const Eigen::Vector3d t_bc = body_T_cam.topRightCorner<3, 1>();
  const int n = static_cast<int>(body_rotations.size());
  const double dt = n > 0 ? (t_end - t_begin) / n : 0.0;
  std::vector<CameraMotionBin> bins(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix3d& R_b = body_rotations[i];
    bins[i].R = (R_bc.transpose() * R_b * R_bc).cast<float>();
    if (body_velocity) {
      // Camera centre at the bin time, in the camera frame at t_end: body
      // displacement (constant velocity) plus the lever arm of the rotation.
      const double age = t_end - (t_begin + (i + 0.5) * dt);
      const Eigen::Vector3d body_pos = -age * (*body_velocity);
      bins[i].c = (R_bc.transpose() * (body_pos + R_b * t_bc - t_bc)).cast<float>();
    }
  }
  return bins;
}

MotionCompensator::MotionCompensator(std::shared_ptr<const CameraModel> camera)
    : camera_(std::move(camera)) {
  if (!camera_) throw std::invalid_argument("MotionCompensator: no camera model");
  const int w = camera_->width(), h = camera_->height();
  if (w <= 0 || h <= 0) throw std::invalid_argument("MotionCompensator: camera has no size");
  // Pinhole-like models lift to z = 1 everywhere: then two floats per pixel
  // keep the table small enough to stay in cache next to the accumulator.
  std::vector<Eigen::Vector3d> rays(static_cast<size_t>(w) * h);
  unit_z_ = true;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Eigen::Vector3d f = camera_->lift(Eigen::Vector2d(x, y));
      if (!f.allFinite() || f.squaredNorm() < 1e-12)
        f.setConstant(std::numeric_limits<double>::quiet_NaN());
      else if (std::abs(f.z() - 1.0) > 1e-9)
        unit_z_ = false;
      rays[static_cast<size_t>(y) * w + x] = f;
    }
  const int stride = unit_z_ ? 2 : 3;
  bearings_.resize(rays.size() * stride);
  for (size_t i = 0; i < rays.size(); ++i)
    for (int k = 0; k < stride; ++k) bearings_[stride * i + k] = static_cast<float>(rays[i][k]);
}

size_t MotionCompensator::accumulate(const EventSpan& events, double t_begin, double t_end,
                                     const std::vector<CameraMotionBin>& bins,
                                     const cv::Mat& inverse_depth, float constant_inverse_depth,
                                     cv::Mat* count, cv::Mat* time_sum) const {
  const int w = width(), h = height();
  const double window = t_end - t_begin;
  if (!inverse_depth.empty() &&
      (inverse_depth.type() != CV_32F || inverse_depth.cols != w || inverse_depth.rows != h))
    throw std::invalid_argument("MotionCompensator: inverse depth map must be CV_32F, camera size");
  cv::Mat acc = cv::Mat::zeros(h, w, CV_32FC2);
  size_t landed = 0;
  if (!events.empty() && window > 0.0) {
    static const std::vector<CameraMotionBin> kIdentity(1);
    const std::vector<CameraMotionBin>& use = bins.empty() ? kIdentity : bins;
    float* a = acc.ptr<float>();
    const float* f = bearings_.data();
    if (const auto* pin = dynamic_cast<const PinholeCamera*>(camera_.get()))
      landed = dispatch(PinholeProjector(pin->params()), unit_z_, f, events, t_begin, window, use,
                             inverse_depth, constant_inverse_depth, w, h, a);
    else if (const auto* kb = dynamic_cast<const KannalaBrandtCamera*>(camera_.get()))
      landed = dispatch(KannalaBrandtProjector(kb->params()), unit_z_, f, events, t_begin, window,
                             use, inverse_depth, constant_inverse_depth, w, h, a);
    else
      landed = dispatch(GenericProjector{camera_.get()}, unit_z_, f, events, t_begin, window, use,
                             inverse_depth, constant_inverse_depth, w, h, a);
  }
  cv::Mat planes[2];
  cv::split(acc, planes);
  *count = planes[0];
  *time_sum = planes[1];
  return landed;
}

}  // namespace e2vins
