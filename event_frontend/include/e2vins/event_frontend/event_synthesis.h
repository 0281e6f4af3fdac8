// ESIM/V2E-style event generator shared by the simulator and the
// frames-to-events converter. Feed it successive log-intensity images with
// their times; every pixel compares its log intensity with a remembered
// reference level and fires an event each time the difference crosses its
// own contrast threshold. Crossing times are interpolated linearly between
// the two samples that bracket them.
//
// Pixel model:
//  - thresholds C+ / C- per pixel, drawn once from N(threshold, sigma),
//    floored at 0.01;
//  - after an event the pixel is blind for refractory_period; a crossing
//    that falls inside it fires at the end of the blind time (if the level
//    is still beyond the threshold) and the reference then resets to the
//    level at that moment, as a real pixel does;
//  - leak: the reference drifts down by leak_rate * C+ per second, so a
//    static pixel fires ON events at about leak_rate Hz (random phase);
//  - shot noise: Poisson events at shot_noise_rate Hz per pixel, random
//    polarity, uniformly spread in time, also subject to the refractory time.
// Output is deterministic from the seed, whatever num_threads is.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "e2vins/common/config.h"
#include "e2vins/common/types.h"

namespace e2vins {

class EventSynthesizer {
 public:
  // Throws std::invalid_argument (one line) on a non-positive size or
  // invalid parameters (negative rates, thresholds <= 0, ...).
  EventSynthesizer(int width, int height, const EventSynthesisConfig& config);

  // Adds one sample (CV_32FC1 log intensity, width x height) at time t.
  // The first sample only sets the references. Events in (t_prev, t] are
  // appended to *events sorted by time (ties: row, then column).
  // Returns false and fills *error (one line) on a wrong image type/size or
  // a time not after the previous one; the state is then unchanged.
  bool addSample(const cv::Mat& log_intensity, double t, std::vector<Event>* events,
                 std::string* error, int num_threads = 1);

  // log(intensity + log_eps) of a CV_32F/CV_64F/CV_8U image (8-bit is scaled
  // to [0,1]; colour is converted to grey first), as CV_32FC1.
  static cv::Mat toLogIntensity(const cv::Mat& intensity, double log_eps);

  int width() const { return width_; }
  int height() const { return height_; }
  bool initialized() const { return initialized_; }
  float thresholdOn(int x, int y) const { return c_on_[index(x, y)]; }
  float thresholdOff(int x, int y) const { return c_off_[index(x, y)]; }
  const EventSynthesisConfig& config() const { return config_; }

 private:
  size_t index(int x, int y) const { return static_cast<size_t>(y) * width_ + x; }
  void processRows(const cv::Mat& next, double t0, double t1, int row_begin, int row_end,
                   std::vector<Event>* out);
  void addShotNoise(double t0, double t1, std::vector<Event>* out);

  int width_, height_;
  EventSynthesisConfig config_;
  bool initialized_ = false;
  double t_prev_ = 0.0;
  uint64_t sample_index_ = 0;
  cv::Mat prev_;                  // previous log intensity, CV_32FC1
  std::vector<float> reference_;  // remembered level per pixel
  std::vector<float> c_on_, c_off_;
  std::vector<double> last_event_;  // time of the last event per pixel
};

}  // namespace e2vins
