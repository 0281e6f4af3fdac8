#include "e2vins/sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

namespace e2vins {
namespace sim {

namespace {
constexpr int kTile = 8;
constexpr double kNear = 0.05;  // m: boxes are clipped here before projection
constexpr double kRange = 250.0;  // m: boxes farther along the street are skipped
constexpr float kFaceShade[3] = {0.85f, 1.0f, 1.15f};  // x-, y-, z-facing faces
}  // namespace

struct Renderer::FrameBox {
  Eigen::Vector3d lo, hi;
  int texture;
  float gain;
  Eigen::Vector2f tex_offset;
  int agent;  // -1 static
};

Renderer::Renderer(std::shared_ptr<const CameraModel> camera, const Eigen::Isometry3d& body_T_cam)
    : camera_(std::move(camera)), body_T_cam_(body_T_cam) {
  width_ = camera_->width();
  height_ = camera_->height();
  rays_.resize(static_cast<size_t>(width_) * height_);
  pixel_angle_.resize(rays_.size());
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const Eigen::Vector3d r = camera_->lift(Eigen::Vector2d(x, y)).normalized();
      const Eigen::Vector3d rx = camera_->lift(Eigen::Vector2d(x + 1, y)).normalized();
      const Eigen::Vector3d ry = camera_->lift(Eigen::Vector2d(x, y + 1)).normalized();
      const size_t i = static_cast<size_t>(y) * width_ + x;
      rays_[i] = r.cast<float>();
      pixel_angle_[i] = static_cast<float>(std::max((rx - r).norm(), (ry - r).norm()));
    }
  }
  tiles_x_ = (width_ + kTile - 1) / kTile;
  const int tiles_y = (height_ + kTile - 1) / kTile;
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < tiles_x_; ++tx) {
      Tile t{tx * kTile, ty * kTile, std::min(width_, (tx + 1) * kTile), std::min(height_, (ty + 1) * kTile),
             std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
             -std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(), false};
      for (int y = t.y0; y < t.y1; ++y) {
        for (int x = t.x0; x < t.x1; ++x) {
          const size_t i = static_cast<size_t>(y) * width_ + x;
          const Eigen::Vector3f& r = rays_[i];
          if (r.z() < 1e-3f) {
            t.unbounded = true;
            continue;
          }
          const float margin = 2.0f * pixel_angle_[i] / r.z();
          t.nx0 = std::min(t.nx0, r.x() / r.z() - margin);
          t.nx1 = std::max(t.nx1, r.x() / r.z() + margin);
          t.ny0 = std::min(t.ny0, r.y() / r.z() - margin);
          t.ny1 = std::max(t.ny1, r.y() / r.z() + margin);
        }
      }
      tiles_.push_back(t);
    }
  }
}

void Renderer::visibleBoxes(const Scene& scene, const BodyState& body, std::vector<FrameBox>* kept,
                            std::vector<Eigen::Vector4d>* rects) const {
  const Eigen::Isometry3d world_T_body = Eigen::Translation3d(body.p) * body.q;
  const Eigen::Isometry3d world_T_cam = world_T_body * body_T_cam_;
  const Eigen::Matrix3d r_cw = world_T_cam.linear().transpose();
  const Eigen::Vector3d origin = world_T_cam.translation();

  // Boxes that may be visible this instant, in the world frame.
  std::vector<FrameBox> boxes;
  auto first = std::lower_bound(scene.boxes.begin(), scene.boxes.end(), origin.x() - 60.0,
                                [](const StaticBox& b, double x) { return b.lo.x() < x; });
  for (auto it = first; it != scene.boxes.end() && it->lo.x() < origin.x() + kRange; ++it) {
    boxes.push_back({it->lo, it->hi, it->texture, it->gain, it->tex_offset, -1});
  }
  for (size_t k = 0; k < scene.agents.size(); ++k) {
    const Agent& a = scene.agents[k];
    const Eigen::Vector3d c = a.center(body.t);
    if (std::abs(c.x() - origin.x()) > kRange) continue;
    boxes.push_back({c - a.half_size, c + a.half_size, a.texture, a.gain, a.tex_offset, static_cast<int>(k)});
  }

  // Project each box (clipped at the near plane) to a normalized-plane rectangle.
  for (const FrameBox& b : boxes) {
    Eigen::Vector3d corners[8];
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d w((c & 1) ? b.hi.x() : b.lo.x(), (c & 2) ? b.hi.y() : b.lo.y(),
                              (c & 4) ? b.hi.z() : b.lo.z());
      corners[c] = r_cw * (w - origin);
    }
    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
    auto addPoint = [&](const Eigen::Vector3d& p) {
      x0 = std::min(x0, p.x() / p.z());
      x1 = std::max(x1, p.x() / p.z());
      y0 = std::min(y0, p.y() / p.z());
      y1 = std::max(y1, p.y() / p.z());
    };
    for (int c = 0; c < 8; ++c) {
      if (corners[c].z() >= kNear) addPoint(corners[c]);
      for (int bit = 1; bit < 8; bit <<= 1) {
        const int d = c | bit;
        if (d == c) continue;
        const double za = corners[c].z(), zb = corners[d].z();
        if ((za - kNear) * (zb - kNear) < 0.0) {
          const double s = (kNear - za) / (zb - za);
          addPoint(corners[c] + s * (corners[d] - corners[c]));
        }
      }
    }
    if (x0 > x1) continue;  // entirely behind the camera
    rects->emplace_back(x0, y0, x1, y1);
    kept->push_back(b);
  }
}

void Renderer::tileLists(const std::vector<Eigen::Vector4d>& rects, int tile_begin, int tile_end,
                         std::vector<int>* tile_start, std::vector<int>* tile_boxes) const {
  tile_start->assign(tiles_.size() + 1, 0);
  tile_boxes->clear();
  for (int t = tile_begin; t < tile_end; ++t) {
    const Tile& tile = tiles_[t];
    (*tile_start)[t] = static_cast<int>(tile_boxes->size());
    for (size_t k = 0; k < rects.size(); ++k) {
      const Eigen::Vector4d& r = rects[k];
      if (tile.unbounded || (r[0] <= tile.nx1 && r[2] >= tile.nx0 && r[1] <= tile.ny1 && r[3] >= tile.ny0)) {
        tile_boxes->push_back(static_cast<int>(k));
      }
    }
  }
  (*tile_start)[tile_end] = static_cast<int>(tile_boxes->size());
}

void Renderer::render(const Scene& scene, const BodyState& body, RenderOutput* out, int threads) const {
  out->intensity.create(height_, width_, CV_32FC1);
  out->object.create(height_, width_, CV_16SC1);
  out->depth.create(height_, width_, CV_32FC1);

  std::vector<FrameBox> kept;
  std::vector<Eigen::Vector4d> rects;
  visibleBoxes(scene, body, &kept, &rects);
  // Per-tile box lists, compressed (start offsets + flat indices).
  std::vector<int> tile_start, tile_boxes;
  tileLists(rects, 0, static_cast<int>(tiles_.size()), &tile_start, &tile_boxes);

  const int n = std::max(1, std::min(threads, static_cast<int>(tiles_.size())));
  if (n == 1) {
    renderTiles(scene, body, kept, tile_start, tile_boxes, 0, static_cast<int>(tiles_.size()), 0, height_, out);
    return;
  }
  std::vector<std::thread> workers;
  for (int k = 0; k < n; ++k) {
    const int a = static_cast<int>(tiles_.size()) * k / n, b = static_cast<int>(tiles_.size()) * (k + 1) / n;
    workers.emplace_back(
        [&, a, b] { renderTiles(scene, body, kept, tile_start, tile_boxes, a, b, 0, height_, out); });
  }
  for (auto& w : workers) w.join();
}

double Renderer::rowTime(double t_mid, double line_delay, int row) const {
  return t_mid + (row - 0.5 * height_) * line_delay;
}

// Row by row: each row gets its own pose, its own boxes (agents where they
// are at that instant) and culls them against its own tiles only.
void Renderer::renderRollingShutter(const Scene& scene, const Trajectory& trajectory, double t_mid,
                                    double line_delay, RenderOutput* out, int threads) const {
  out->intensity.create(height_, width_, CV_32FC1);
  out->object.create(height_, width_, CV_16SC1);
  out->depth.create(height_, width_, CV_32FC1);
  auto rows = [&](int y_begin, int y_end) {
    std::vector<FrameBox> kept;
    std::vector<Eigen::Vector4d> rects;
    std::vector<int> tile_start, tile_boxes;
    for (int y = y_begin; y < y_end; ++y) {
      const BodyState body = trajectory.at(rowTime(t_mid, line_delay, y));
      kept.clear();
      rects.clear();
      visibleBoxes(scene, body, &kept, &rects);
      const int tile_begin = (y / kTile) * tiles_x_, tile_end = tile_begin + tiles_x_;
      tileLists(rects, tile_begin, tile_end, &tile_start, &tile_boxes);
      renderTiles(scene, body, kept, tile_start, tile_boxes, tile_begin, tile_end, y, y + 1, out);
    }
  };
  const int n = std::max(1, std::min(threads, height_));
  if (n == 1) {
    rows(0, height_);
    return;
  }
  std::vector<std::thread> workers;
  for (int k = 0; k < n; ++k) workers.emplace_back(rows, height_ * k / n, height_ * (k + 1) / n);
  for (auto& w : workers) w.join();
}

void Renderer::renderTiles(const Scene& scene, const BodyState& body, const std::vector<FrameBox>& boxes,
                           const std::vector<int>& tile_start, const std::vector<int>& tile_boxes,
                           int tile_begin, int tile_end, int row_begin, int row_end, RenderOutput* out) const {
  const Eigen::Isometry3d world_T_cam = (Eigen::Translation3d(body.p) * body.q) * body_T_cam_;
  const Eigen::Matrix3d r_wc = world_T_cam.linear();
  const Eigen::Vector3d o = world_T_cam.translation();
  const double inf = std::numeric_limits<double>::infinity();

  for (int t = tile_begin; t < tile_end; ++t) {
    const Tile& tile = tiles_[t];
    const int* list = tile_boxes.data() + tile_start[t];
    const int count = tile_start[t + 1] - tile_start[t];
    for (int y = std::max(tile.y0, row_begin); y < std::min(tile.y1, row_end); ++y) {
      float* intensity = out->intensity.ptr<float>(y);
      int16_t* object = out->object.ptr<int16_t>(y);
      float* depth = out->depth.ptr<float>(y);
      for (int x = tile.x0; x < tile.x1; ++x) {
        const size_t i = static_cast<size_t>(y) * width_ + x;
        const Eigen::Vector3d d = r_wc * rays_[i].cast<double>();
        enum { kSky, kGround, kFacade, kBox } hit = kSky;
        double best = inf;
        int best_box = -1, best_axis = 0, side = 0;
        const Building* building = nullptr;
        if (d.z() < -1e-9) {
          best = -o.z() / d.z();
          hit = kGround;
        }
        if (std::abs(d.y()) > 1e-9) {
          side = d.y() > 0.0 ? 0 : 1;
          const double tf = (scene.facade_y[side] - o.y()) / d.y();
          if (tf > 0.0 && tf < best) {
            const double hx = o.x() + tf * d.x(), hz = o.z() + tf * d.z();
            const auto& list_b = scene.buildings[side];
            auto it = std::upper_bound(list_b.begin(), list_b.end(), hx,
                                       [](double v, const Building& b) { return v < b.x0; });
            if (it != list_b.begin()) {
              --it;
              if (hx <= it->x1 && hz <= it->height) {
                best = tf;
                hit = kFacade;
                building = &*it;
              }
            }
          }
        }
        const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
        for (int k = 0; k < count; ++k) {
          const FrameBox& b = boxes[list[k]];
          double t_near = -inf, t_far = inf;
          int axis = 0;
          for (int a = 0; a < 3; ++a) {
            const double t1 = (b.lo[a] - o[a]) * inv[a], t2 = (b.hi[a] - o[a]) * inv[a];
            const double lo = std::min(t1, t2), hi = std::max(t1, t2);
            if (lo > t_near) {
              t_near = lo;
              axis = a;
            }
            t_far = std::min(t_far, hi);
          }
          if (t_near <= t_far && t_near > 1e-4 && t_near < best) {
            best = t_near;
            best_box = list[k];
            best_axis = axis;
            hit = kBox;
          }
        }

        float value = scene.sky;
        int16_t id = -1;
        const double angle = pixel_angle_[i];
        if (hit != kSky) {
          const Eigen::Vector3d p = o + best * d;
          if (hit == kGround) {
            const double fp = best * angle / std::max(std::abs(d.z()), 0.05);
            const float gain = std::abs(p.y()) < scene.road_half_width ? 0.85f : 1.1f;
            value = gain * scene.textures[scene.ground_texture].sample(p.x(), p.y(), fp);
          } else if (hit == kFacade) {
            const double fp = best * angle / std::max(std::abs(d.y()), 0.05);
            value = building->gain * scene.textures[scene.facade_texture[side]].sample(p.x(), p.z(), fp);
          } else {
            const FrameBox& b = boxes[best_box];
            const Eigen::Vector3d local = p - b.lo;
            const int ua = best_axis == 0 ? 1 : 0, va = best_axis == 2 ? 1 : 2;
            const double fp = best * angle / std::max(std::abs(d[best_axis]), 0.05);
            value = b.gain * kFaceShade[best_axis] *
                    scene.textures[b.texture].sample(local[ua] + b.tex_offset.x(), local[va] + b.tex_offset.y(), fp);
            id = static_cast<int16_t>(b.agent);
          }
        }
        intensity[x] = std::min(1.0f, std::max(0.0f, value));
        object[x] = id;
        // best is the distance along the unit ray; its z share is the depth.
        depth[x] = hit == kSky ? std::numeric_limits<float>::infinity() : static_cast<float>(best * rays_[i].z());
      }
    }
  }
}

cv::Mat Renderer::movingMask(const Scene& scene, const RenderOutput& rendered, double t) {
  std::vector<uint8_t> moving(scene.agents.size());
  for (size_t k = 0; k < scene.agents.size(); ++k) moving[k] = scene.agents[k].speed(t) > kMovingSpeed;
  cv::Mat mask(rendered.object.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < mask.rows; ++y) {
    const int16_t* id = rendered.object.ptr<int16_t>(y);
    uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (id[x] >= 0 && moving[id[x]]) m[x] = 255;
    }
  }
  return mask;
}

}  // namespace sim
}  // namespace e2vins
