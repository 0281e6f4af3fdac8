// Ray-casting renderer: one precomputed ray per pixel (from the camera
// model's lift()), intersected with the ground, the facades and the boxes
// that can reach the pixel's 8x8 tile (boxes are culled per tile by their
// projected bounds, which keeps the per-pixel work small).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "e2vins/common/camera_model.h"
#include "e2vins/sim/scene.h"
#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace sim {

struct RenderOutput {
  cv::Mat intensity;  // CV_32FC1 in [0,1]
  cv::Mat object;     // CV_16SC1: index of the agent seen first, -1 for the static world
  cv::Mat depth;      // CV_32FC1: camera-frame z of the first hit (m), +inf for the sky
};

class Renderer {
 public:
  Renderer(std::shared_ptr<const CameraModel> camera, const Eigen::Isometry3d& body_T_cam);

  void render(const Scene& scene, const BodyState& body, RenderOutput* out, int threads) const;
  // Rolling shutter: row y shows the world (camera and agents) at
  // rowTime(t_mid, line_delay, y), as VINS-Mono models it: the middle row
  // at t_mid, line_delay = readout / height between rows.
  void renderRollingShutter(const Scene& scene, const Trajectory& trajectory, double t_mid, double line_delay,
                            RenderOutput* out, int threads) const;
  double rowTime(double t_mid, double line_delay, int row) const;

  // 255 where the first hit is an agent moving faster than kMovingSpeed at t.
  static cv::Mat movingMask(const Scene& scene, const RenderOutput& rendered, double t);

  const CameraModel& camera() const { return *camera_; }

 private:
  struct Tile {
    int x0, y0, x1, y1;       // pixel range [x0,x1) x [y0,y1)
    float nx0, ny0, nx1, ny1;  // bounds of its rays on the normalized plane
    bool unbounded;            // some ray is not in front: never culled
  };
  struct FrameBox;  // per-render box in the world frame
  // The boxes that may be seen from `body` and their normalized-plane bounds.
  void visibleBoxes(const Scene& scene, const BodyState& body, std::vector<FrameBox>* kept,
                    std::vector<Eigen::Vector4d>* rects) const;
  // Per-tile box lists of tiles [tile_begin, tile_end), compressed (start offsets + flat indices).
  void tileLists(const std::vector<Eigen::Vector4d>& rects, int tile_begin, int tile_end,
                 std::vector<int>* tile_start, std::vector<int>* tile_boxes) const;
  // Pixels of tiles [tile_begin, tile_end) within rows [row_begin, row_end).
  void renderTiles(const Scene& scene, const BodyState& body, const std::vector<FrameBox>& boxes,
                   const std::vector<int>& tile_start, const std::vector<int>& tile_boxes, int tile_begin,
                   int tile_end, int row_begin, int row_end, RenderOutput* out) const;

  std::shared_ptr<const CameraModel> camera_;
  Eigen::Isometry3d body_T_cam_;
  int width_, height_;
  std::vector<Eigen::Vector3f> rays_;  // unit rays in the camera frame
  std::vector<float> pixel_angle_;     // angular size of each pixel (rad)
  std::vector<Tile> tiles_;
  int tiles_x_ = 0;
};

}  // namespace sim
}  // namespace e2vins
