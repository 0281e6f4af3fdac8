#include "oracle_tracks.h"

#include <cmath>
#include <vector>

namespace e2vins {
namespace sim {
namespace {

constexpr double kMinDepth = 0.1;  // m in front of the camera

// The rendered depth at the pixel nearest to (u, v); false for the sky and
// for moving objects. Nearest, not interpolated: at a depth edge any one
// surface's point gives consistent tracks, a blend of two would not.
bool staticDepthAt(const RenderOutput& rendered, double u, double v, double* z) {
  const int x = static_cast<int>(std::lround(u)), y = static_cast<int>(std::lround(v));
  if (x < 0 || y < 0 || x >= rendered.depth.cols || y >= rendered.depth.rows) return false;
  if (rendered.object.at<int16_t>(y, x) != -1) return false;
  *z = rendered.depth.at<float>(y, x);
  return std::isfinite(*z) && *z > kMinDepth;
}

}  // namespace

OracleTracks::OracleTracks(const CameraModel& camera, const Eigen::Isometry3d& body_T_cam, double pixel_noise,
                           uint64_t noise_seed)
    : camera_(camera), body_T_cam_(body_T_cam), pixel_noise_(pixel_noise), rng_(noise_seed) {}

void OracleTracks::apply(const BodyState& body, const RenderOutput& rendered, FeatureFrame* frame) {
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  world_T_body.linear() = body.q.toRotationMatrix();
  world_T_body.translation() = body.p;
  const Eigen::Isometry3d world_T_cam = world_T_body * body_T_cam_;
  const Eigen::Isometry3d cam_T_world = world_T_cam.inverse();
  std::vector<FeatureObservation> kept;
  kept.reserve(frame->features.size());
  for (FeatureObservation obs : frame->features) {
    auto found = truth_.find(obs.id);
    if (found == truth_.end()) {
      Truth truth;
      double z;
      if (staticDepthAt(rendered, obs.u, obs.v, &z)) {
        truth.usable = true;
        truth.world = world_T_cam * Eigen::Vector3d(obs.x * z, obs.y * z, z);
      }
      found = truth_.emplace(obs.id, truth).first;
    }
    Truth& truth = found->second;
    const Eigen::Vector3d p_cam = cam_T_world * truth.world;
    Eigen::Vector2d pixel;
    if (!truth.usable || p_cam.z() < kMinDepth || !camera_.project(p_cam, &pixel)) {
      ++dropped_;
      continue;
    }
    if (pixel_noise_ > 0.0) pixel += pixel_noise_ * Eigen::Vector2d(rng_.gaussian(1.0), rng_.gaussian(1.0));
    const Eigen::Vector3d ray = camera_.lift(pixel);
    if (!(ray.z() > 0.0)) {
      ++dropped_;
      continue;
    }
    const Eigen::Vector2d xy(ray.x() / ray.z(), ray.y() / ray.z());
    obs.u = pixel.x();
    obs.v = pixel.y();
    obs.x = xy.x();
    obs.y = xy.y();
    obs.vx = obs.vy = 0.0;
    if (truth.has_prev && frame->t > truth.prev_t) {
      obs.vx = (xy.x() - truth.prev_xy.x()) / (frame->t - truth.prev_t);
      obs.vy = (xy.y() - truth.prev_xy.y()) / (frame->t - truth.prev_t);
    }
    truth.prev_t = frame->t;
    truth.prev_xy = xy;
    truth.has_prev = true;
    kept.push_back(obs);
  }
  frame->features = std::move(kept);
}

}  // namespace sim
}  // namespace e2vins
