// Synthetic images and configs for the feature tracker tests and benchmark.
#pragma once

#include <complex>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "e2vins/common/camera_model.h"
#include "e2vins/common/config.h"

namespace e2vins {
namespace test {

// A config with one undistorted pinhole camera (VIODE-like intrinsics).
inline Config makeTrackerConfig(int width = 752, int height = 480) {
  Config config;
  config.image_width = width;
  config.image_height = height;
  PinholeCamera::Params p;
  p.width = width;
  p.height = height;
  p.fx = p.fy = 376.0;
  p.cx = 0.5 * width;
  p.cy = 0.5 * height;
  CameraConfig cam;
  cam.model = std::make_shared<PinholeCamera>(p);
  config.cameras = {cam};
  config.num_of_cam = 1;
  config.max_cnt = 150;
  config.min_dist = 30;
  config.F_threshold = 1.0;
  config.flow_back = true;
  config.show_track = false;
  config.freq = 0.0;
  return config;
}

// Random grey blocks, smoothed: corners everywhere, gradients that KLT can
// follow to sub-pixel precision. CV_32F, values in [0, 255].
inline cv::Mat makeTexture(int width, int height, unsigned seed, int block = 7, double sigma = 1.5) {
  cv::RNG rng(seed);
  cv::Mat coarse((height + block - 1) / block, (width + block - 1) / block, CV_32F);
  rng.fill(coarse, cv::RNG::UNIFORM, 20.0, 235.0);
  cv::Mat fine;
  cv::resize(coarse, fine, cv::Size(coarse.cols * block, coarse.rows * block), 0, 0, cv::INTER_NEAREST);
  fine = fine(cv::Rect(0, 0, width, height)).clone();
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), sigma);
  return fine;
}

// A textured plane larger than the image by `margin` on every side, seen
// through a window that slides with it: view(d)(x) = texture(x - d + margin).
// Shifts are applied as a phase ramp in the Fourier domain, which is exact
// for any sub-pixel amount (a polynomial interpolating warp is not: OpenCV's
// cubic warp is off by ~0.05 px at quarter pixels). The texture wraps around
// periodically, far outside the image as long as |d| < margin.
class Scene {
 public:
  Scene(int width, int height, unsigned seed, int margin = 100, int block = 7, double sigma = 1.5)
      : width_(width), height_(height), margin_(margin) {
    const cv::Mat texture = makeTexture(cv::getOptimalDFTSize(width + 2 * margin),
                                        cv::getOptimalDFTSize(height + 2 * margin), seed, block, sigma);
    cv::dft(texture, spectrum_, cv::DFT_COMPLEX_OUTPUT);
  }

  // CV_32F view after the world moved by (dx, dy) pixels; |d| < margin.
  cv::Mat viewF(double dx, double dy) const {
    const int cols = spectrum_.cols, rows = spectrum_.rows;
    auto ramp = [](int n, double shift) {
      std::vector<std::complex<double>> r(n);
      for (int k = 0; k < n; ++k) {
        const double freq = (k <= n / 2 ? k : k - n) / static_cast<double>(n);
        r[k] = std::polar(1.0, -2.0 * CV_PI * freq * shift);
      }
      return r;
    };
    const auto rx = ramp(cols, dx), ry = ramp(rows, dy);
    cv::Mat shifted_spectrum(spectrum_.size(), spectrum_.type());
    for (int y = 0; y < rows; ++y) {
      const cv::Vec2f* in = spectrum_.ptr<cv::Vec2f>(y);
      cv::Vec2f* out = shifted_spectrum.ptr<cv::Vec2f>(y);
      for (int x = 0; x < cols; ++x) {
        const std::complex<double> z = std::complex<double>(in[x][0], in[x][1]) * rx[x] * ry[y];
        out[x] = cv::Vec2f(static_cast<float>(z.real()), static_cast<float>(z.imag()));
      }
    }
    cv::Mat plane;
    cv::dft(shifted_spectrum, plane, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
    return plane(cv::Rect(margin_, margin_, width_, height_)).clone();
  }
  cv::Mat view(double dx, double dy) const {
    cv::Mat out;
    viewF(dx, dy).convertTo(out, CV_8U);
    return out;
  }

 private:
  int width_, height_, margin_;
  cv::Mat spectrum_;  // CV_32FC2
};

inline cv::Mat to8u(const cv::Mat& image) {
  cv::Mat out;
  image.convertTo(out, CV_8U);
  return out;
}

}  // namespace test
}  // namespace e2vins
