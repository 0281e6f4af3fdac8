#include "e2vins/feature_tracker/corner_detector.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace e2vins {
namespace {

// Tiles are scored when any of their pixels is open. Smaller tiles skip
// more masked area; larger ones cost fewer OpenCV calls.
constexpr int kTile = 48;
constexpr int kBlockSize = 3;   // structure tensor window (goodFeaturesToTrack default)
constexpr int kSobelSize = 3;
// Scoring margin: the Sobel reads the parent image beyond the ROI, the box
// filter of the tensor does not, so its outermost ring is approximate. Two
// pixels leave the tile and the one-pixel ring that non-maximum suppression
// reads exact.
constexpr int kMargin = 2;

cv::Rect grown(const cv::Rect& r, int by, const cv::Size& size) {
  return cv::Rect(r.x - by, r.y - by, r.width + 2 * by, r.height + 2 * by) & cv::Rect(0, 0, size.width, size.height);
}

}  // namespace

void CornerDetector::detect(const cv::Mat& gray, const cv::Mat& mask, int max_corners, double quality,
                            double min_distance, std::vector<cv::Point2f>* corners) {
  corners->clear();
  CV_Assert(gray.type() == CV_8UC1 && mask.type() == CV_8UC1 && mask.size() == gray.size());
  if (max_corners <= 0) return;
  const cv::Size size = gray.size();
  response_.create(size, CV_32F);

  // Score the open tiles (and the ring around each that NMS reads).
  tiles_.clear();
  double strongest = 0.0;
  for (int y0 = 0; y0 < size.height; y0 += kTile) {
    for (int x0 = 0; x0 < size.width; x0 += kTile) {
      const cv::Rect tile = cv::Rect(x0, y0, kTile, kTile) & cv::Rect(0, 0, size.width, size.height);
      if (cv::countNonZero(mask(tile)) == 0) continue;
      const cv::Rect scored = grown(tile, kMargin, size);
      cv::cornerMinEigenVal(gray(scored), tile_response_, kBlockSize, kSobelSize);
      const cv::Rect exact = grown(tile, 1, size);
      tile_response_(exact - scored.tl()).copyTo(response_(exact));
      double tile_max = 0.0;
      cv::minMaxLoc(response_(tile), nullptr, &tile_max, nullptr, nullptr, mask(tile));
      strongest = std::max(strongest, tile_max);
      tiles_.push_back(tile);
    }
  }
  if (!(strongest > 0.0)) return;
  const float threshold = static_cast<float>(strongest * quality);

  // Local maxima above the threshold (a neighbour equal in value does not
  // suppress, as with goodFeaturesToTrack's dilate-and-compare).
  candidates_.clear();
  for (const cv::Rect& tile : tiles_) {
    const int y_begin = std::max(tile.y, 1), y_end = std::min(tile.y + tile.height, size.height - 1);
    const int x_begin = std::max(tile.x, 1), x_end = std::min(tile.x + tile.width, size.width - 1);
    for (int y = y_begin; y < y_end; ++y) {
      const float* above = response_.ptr<float>(y - 1);
      const float* row = response_.ptr<float>(y);
      const float* below = response_.ptr<float>(y + 1);
      const uchar* open = mask.ptr<uchar>(y);
      for (int x = x_begin; x < x_end; ++x) {
        const float v = row[x];
        if (!open[x] || !(v > threshold)) continue;
        if (v < row[x - 1] || v < row[x + 1] || v < above[x - 1] || v < above[x] || v < above[x + 1] ||
            v < below[x - 1] || v < below[x] || v < below[x + 1])
          continue;
        candidates_.push_back({v, x, y});
      }
    }
  }
  std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& b) {
    if (a.response != b.response) return a.response > b.response;
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });

  // Strongest first, skipping any closer than min_distance to one taken.
  const double cell = std::max(1.0, min_distance);
  const int grid_w = static_cast<int>(std::ceil(size.width / cell)), grid_h = static_cast<int>(std::ceil(size.height / cell));
  grid_.resize(static_cast<size_t>(grid_w) * grid_h);
  for (auto& c : grid_) c.clear();
  const double min_sq = min_distance * min_distance;
  for (const Candidate& c : candidates_) {
    if (static_cast<int>(corners->size()) >= max_corners) break;
    const int gx = static_cast<int>(c.x / cell), gy = static_cast<int>(c.y / cell);
    bool far_enough = true;
    for (int ny = std::max(0, gy - 1); far_enough && ny <= std::min(grid_h - 1, gy + 1); ++ny) {
      for (int nx = std::max(0, gx - 1); far_enough && nx <= std::min(grid_w - 1, gx + 1); ++nx) {
        for (const cv::Point2f& p : grid_[static_cast<size_t>(ny) * grid_w + nx]) {
          const double dx = p.x - c.x, dy = p.y - c.y;
          if (dx * dx + dy * dy < min_sq) {
            far_enough = false;
            break;
          }
        }
      }
    }
    if (!far_enough) continue;
    const cv::Point2f p(static_cast<float>(c.x), static_cast<float>(c.y));
    grid_[static_cast<size_t>(gy) * grid_w + gx].push_back(p);
    corners->push_back(p);
  }
}

}  // namespace e2vins
