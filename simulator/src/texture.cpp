#include "e2vins/sim/texture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>

#include <opencv2/imgproc.hpp>

namespace e2vins {
namespace sim {
namespace {

// Fills a wrapped rectangle so the texture tiles seamlessly.
void fillWrapped(cv::Mat* img, int x0, int y0, int w, int h, float value) {
  const int n = img->rows;
  for (int y = y0; y < y0 + h; ++y) {
    float* row = img->ptr<float>(((y % n) + n) % n);
    for (int x = x0; x < x0 + w; ++x) row[((x % n) + n) % n] = value;
  }
}

struct Scale {
  int count, min_size, max_size;  // texels
  float contrast;
};

}  // namespace

Texture::Texture(TextureStyle style, int size, double texel, uint64_t seed)
    : texel_(texel), inv_texel_(1.0 / texel) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  float base = 0.45f;
  std::array<Scale, 3> scales{};
  switch (style) {
    case TextureStyle::kGround:
      base = 0.35f;
      scales = {{{40, 20, 80, 0.10f}, {250, 4, 20, 0.2f}, {150, 1, 4, 0.12f}}};
      break;
    case TextureStyle::kFacade:
      base = 0.55f;
      scales = {{{30, 30, 100, 0.25f}, {200, 5, 25, 0.35f}, {100, 2, 5, 0.2f}}};
      break;
    case TextureStyle::kObject:
      base = 0.5f;
      scales = {{{20, 15, 60, 0.3f}, {150, 4, 20, 0.4f}, {60, 1, 4, 0.2f}}};
      break;
    case TextureStyle::kVehicle:
      base = 0.4f;
      scales = {{{12, 30, 90, 0.35f}, {100, 5, 25, 0.45f}, {80, 2, 5, 0.25f}}};
      break;
    case TextureStyle::kFlat:
      base = 0.5f;
      scales = {{{4, 60, 200, 0.05f}, {3, 8, 30, 0.04f}, {0, 1, 2, 0.0f}}};
      break;
  }
  cv::Mat img(size, size, CV_32FC1, cv::Scalar(base));
  for (const Scale& s : scales) {
    std::uniform_int_distribution<int> pos(0, size - 1), extent(s.min_size, s.max_size);
    for (int k = 0; k < s.count; ++k) {
      const int x = pos(rng), y = pos(rng), w = extent(rng), h = extent(rng);
      const float value = std::clamp(base + s.contrast * (2.0f * unit(rng) - 1.0f) * 1.6f, 0.04f, 0.92f);
      fillWrapped(&img, x, y, w, h, value);
    }
  }
  // A touch of pre-blur against aliasing at level 0.
  cv::Mat padded;
  cv::copyMakeBorder(img, padded, 2, 2, 2, 2, cv::BORDER_WRAP);
  cv::GaussianBlur(padded, padded, cv::Size(3, 3), 0.6, 0.6);
  img = padded(cv::Rect(2, 2, size, size)).clone();
  cv::Mat level = img;
  while (true) {
    cv::Mat bytes;
    level.convertTo(bytes, CV_8U, 255.0, 0.5);
    levels_.push_back(bytes);
    if (level.rows <= 4) break;
    cv::Mat next;
    cv::resize(level, next, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    level = next;
  }
}

float Texture::sample(double u, double v, double footprint) const {
  // Mip level = floor(log2(footprint / texel)), read from the double's exponent.
  const double ratio = footprint * inv_texel_;
  int lvl = 0;
  if (ratio >= 2.0) {
    uint64_t bits;
    std::memcpy(&bits, &ratio, sizeof(bits));
    lvl = std::min(static_cast<int>((bits >> 52) & 0x7ff) - 1023, numLevels() - 1);
  }
  const cv::Mat& img = levels_[lvl];
  const int n = img.rows;
  const double scale = inv_texel_ / static_cast<double>(1 << lvl);
  const double fx = u * scale - 0.5, fy = v * scale - 0.5;
  const double flx = std::floor(fx), fly = std::floor(fy);
  const float ax = static_cast<float>(fx - flx), ay = static_cast<float>(fy - fly);
  // n is a power of two: wrap with a mask (handles negatives in two's complement).
  const int mask = n - 1;
  const int x0 = static_cast<int>(static_cast<long long>(flx) & mask), x1 = (x0 + 1) & mask;
  const int y0 = static_cast<int>(static_cast<long long>(fly) & mask), y1 = (y0 + 1) & mask;
  const uint8_t* r0 = img.ptr<uint8_t>(y0);
  const uint8_t* r1 = img.ptr<uint8_t>(y1);
  const float top = r0[x0] + ax * (static_cast<float>(r0[x1]) - r0[x0]);
  const float bottom = r1[x0] + ax * (static_cast<float>(r1[x1]) - r1[x0]);
  return (top + ay * (bottom - top)) * (1.0f / 255.0f);
}

}  // namespace sim
}  // namespace e2vins
