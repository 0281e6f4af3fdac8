// Procedural, tileable textures rich in corners (random rectangles at a few
// scales) with a mip pyramid, sampled by world coordinates and footprint.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace e2vins {
namespace sim {

// kFlat: a few large panels of low contrast (a bus side, a plain van), whose
// events come mostly from its outline.
enum class TextureStyle { kGround, kFacade, kObject, kVehicle, kFlat };

class Texture {
 public:
  // size: texels per side (power of two); texel: metres per texel.
  Texture(TextureStyle style, int size, double texel, uint64_t seed);

  // Albedo in [0,1] at world-surface coordinates (u, v) in metres, for a
  // pixel footprint of `footprint` metres (chooses the mip level).
  float sample(double u, double v, double footprint) const;

  const cv::Mat& level(int i) const { return levels_[i]; }
  int numLevels() const { return static_cast<int>(levels_.size()); }

 private:
  double texel_;
  double inv_texel_;
  std::vector<cv::Mat> levels_;  // CV_8UC1 (compact: cache-friendly), level 0 = full resolution
};

}  // namespace sim
}  // namespace e2vins
