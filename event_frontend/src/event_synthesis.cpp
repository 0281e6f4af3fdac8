#include "e2vins/event_frontend/event_synthesis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include <opencv2/imgproc.hpp>

namespace e2vins {
namespace {

constexpr float kMinThreshold = 0.01f;

uint64_t mixSeed(uint64_t a, uint64_t b) {
  // splitmix64 finalizer over a combination: decorrelates nearby seeds.
  uint64_t z = a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

bool eventBefore(const Event& a, const Event& b) {
  if (a.t != b.t) return a.t < b.t;
  if (a.y != b.y) return a.y < b.y;
  if (a.x != b.x) return a.x < b.x;
  return a.polarity < b.polarity;
}

void checkConfig(const EventSynthesisConfig& c) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("event synthesis: " + what);
  };
  if (!(c.threshold_pos > 0.0)) fail("threshold_pos must be > 0");
  if (!(c.threshold_neg > 0.0)) fail("threshold_neg must be > 0");
  if (!(c.threshold_sigma >= 0.0)) fail("threshold_sigma must be >= 0");
  if (!(c.refractory_period >= 0.0)) fail("refractory_period must be >= 0");
  if (!(c.shot_noise_rate >= 0.0)) fail("shot_noise_rate must be >= 0");
  if (!(c.leak_rate >= 0.0)) fail("leak_rate must be >= 0");
  if (!(c.log_eps > 0.0)) fail("log_eps must be > 0");
}

}  // namespace

EventSynthesizer::EventSynthesizer(int width, int height, const EventSynthesisConfig& config)
    : width_(width), height_(height), config_(config) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535) {
    throw std::invalid_argument("event synthesis: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is out of range");
  }
  checkConfig(config);
  const size_t n = static_cast<size_t>(width) * height;
  c_on_.resize(n);
  c_off_.resize(n);
  reference_.assign(n, 0.0f);
  last_event_.assign(n, -std::numeric_limits<double>::infinity());
  std::mt19937_64 rng(mixSeed(config.seed, 0x7468726573686f6cull));
  std::normal_distribution<double> spread(0.0, 1.0);
  for (size_t i = 0; i < n; ++i) {
    c_on_[i] = std::max(kMinThreshold,
                        static_cast<float>(config.threshold_pos + config.threshold_sigma * spread(rng)));
    c_off_[i] = std::max(kMinThreshold,
                         static_cast<float>(config.threshold_neg + config.threshold_sigma * spread(rng)));
  }
}

cv::Mat EventSynthesizer::toLogIntensity(const cv::Mat& intensity, double log_eps) {
  cv::Mat grey = intensity;
  if (intensity.channels() == 3) cv::cvtColor(intensity, grey, cv::COLOR_BGR2GRAY);
  cv::Mat linear;
  const double scale = grey.depth() == CV_8U ? 1.0 / 255.0 : 1.0;
  grey.convertTo(linear, CV_32F, scale, log_eps);
  cv::Mat out;
  cv::log(cv::max(linear, 1e-12), out);
  return out;
}

bool EventSynthesizer::addSample(const cv::Mat& log_intensity, double t, std::vector<Event>* events,
                                 std::string* error, int num_threads) {
  if (log_intensity.type() != CV_32FC1 || log_intensity.cols != width_ ||
      log_intensity.rows != height_) {
    if (error) {
      *error = "event synthesis: expected a " + std::to_string(width_) + "x" +
               std::to_string(height_) + " CV_32FC1 log-intensity image, got " +
               std::to_string(log_intensity.cols) + "x" + std::to_string(log_intensity.rows) +
               " of type " + std::to_string(log_intensity.type());
    }
    return false;
  }
  if (!std::isfinite(t) || (initialized_ && !(t > t_prev_))) {
    if (error) {
      *error = "event synthesis: sample time " + std::to_string(t) +
               " is not after the previous one (" + std::to_string(t_prev_) + ")";
    }
    return false;
  }
  if (!initialized_) {
    prev_ = log_intensity.clone();
    std::mt19937_64 rng(mixSeed(config_.seed, 0x6c65616bull));
    std::uniform_real_distribution<float> phase(0.0f, 1.0f);
    for (int y = 0; y < height_; ++y) {
      const float* row = prev_.ptr<float>(y);
      for (int x = 0; x < width_; ++x) {
        const size_t i = index(x, y);
        // Random leak phase so that leak events do not fire in lockstep.
        reference_[i] = config_.leak_rate > 0.0 ? row[x] - phase(rng) * c_on_[i] : row[x];
      }
    }
    initialized_ = true;
    t_prev_ = t;
    sample_index_ = 1;
    return true;
  }

  const double t0 = t_prev_;
  std::vector<Event> fresh;
  const int threads = std::max(1, std::min(num_threads, height_));
  if (threads == 1) {
    processRows(log_intensity, t0, t, 0, height_, &fresh);
  } else {
    std::vector<std::vector<Event>> parts(threads);
    std::vector<std::thread> workers;
    for (int k = 0; k < threads; ++k) {
      const int r0 = height_ * k / threads, r1 = height_ * (k + 1) / threads;
      workers.emplace_back([&, k, r0, r1] { processRows(log_intensity, t0, t, r0, r1, &parts[k]); });
    }
    for (auto& w : workers) w.join();
    for (auto& p : parts) fresh.insert(fresh.end(), p.begin(), p.end());
  }
  addShotNoise(t0, t, &fresh);
  std::sort(fresh.begin(), fresh.end(), [](const Event& a, const Event& b) { return eventBefore(a, b); });
  events->insert(events->end(), fresh.begin(), fresh.end());

  log_intensity.copyTo(prev_);
  t_prev_ = t;
  ++sample_index_;
  return true;
}

void EventSynthesizer::processRows(const cv::Mat& next, double t0, double t1, int row_begin,
                                   int row_end, std::vector<Event>* out) {
  const double dt = t1 - t0;
  const double refractory = config_.refractory_period;
  const double leak_per_interval = config_.leak_rate * dt;
  for (int y = row_begin; y < row_end; ++y) {
    const float* l0_row = prev_.ptr<float>(y);
    const float* l1_row = next.ptr<float>(y);
    for (int x = 0; x < width_; ++x) {
      const size_t i = index(x, y);
      const double c_on = c_on_[i], c_off = c_off_[i];
      const double l0 = l0_row[x], l1 = l1_row[x];
      const double r0 = reference_[i];
      const double leak = leak_per_interval * c_on;
      // Difference D(s) = L(s) - R(s) is linear in s in [0,1]; events shift it.
      const double d_start = l0 - r0;
      const double slope = (l1 - l0) + leak;
      double shift = 0.0;
      double d_end = d_start + slope - shift;
      if (d_end < c_on && d_end > -c_off) {  // the common case: nothing fires
        reference_[i] = static_cast<float>(l1 - d_end);
        continue;
      }
      double last = last_event_[i];
      while (true) {
        d_end = d_start + slope - shift;
        const bool on = d_end >= c_on;
        if (!on && d_end > -c_off) break;
        const double level = on ? c_on : -c_off;
        double s = 0.0;
        if ((on && slope > 0.0) || (!on && slope < 0.0)) {
          s = std::clamp((level + shift - d_start) / slope, 0.0, 1.0);
        }
        double tc = t0 + s * dt;
        bool delayed = false;
        if (tc < last + refractory) {
          tc = last + refractory;
          delayed = true;
          if (tc > t1) break;  // still blind: fires in a later interval
          s = (tc - t0) / dt;
          const double d_now = d_start + slope * s - shift;
          if (on ? d_now < c_on : d_now > -c_off) break;  // came back meanwhile
        }
        if (tc <= t0) tc = std::nextafter(t0, t1);  // keep events inside (t0, t1]
        out->push_back(Event{tc, static_cast<uint16_t>(x), static_cast<uint16_t>(y), on});
        last = tc;
        if (delayed) {
          shift = d_start + slope * s;  // the pixel resets to the level it sees now
        } else {
          shift += level;
        }
      }
      last_event_[i] = last;
      reference_[i] = static_cast<float>(l1 - (d_start + slope - shift));
    }
  }
}

void EventSynthesizer::addShotNoise(double t0, double t1, std::vector<Event>* out) {
  if (config_.shot_noise_rate <= 0.0) return;
  const double dt = t1 - t0;
  std::mt19937_64 rng(mixSeed(config_.seed, sample_index_));
  std::poisson_distribution<long> count(config_.shot_noise_rate * dt * width_ * height_);
  std::uniform_int_distribution<size_t> pixel(0, static_cast<size_t>(width_) * height_ - 1);
  std::uniform_real_distribution<double> when(0.0, 1.0);
  std::bernoulli_distribution polarity(0.5);
  const long n = count(rng);
  std::vector<Event> noise;
  noise.reserve(n);
  for (long k = 0; k < n; ++k) {
    const size_t i = pixel(rng);
    const double t = t0 + (1.0 - when(rng)) * dt;  // in (t0, t1]
    noise.push_back(Event{t, static_cast<uint16_t>(i % width_), static_cast<uint16_t>(i / width_), polarity(rng)});
  }
  // In time order, so the refractory check sees each pixel's events in sequence.
  std::sort(noise.begin(), noise.end(), [](const Event& a, const Event& b) { return eventBefore(a, b); });
  for (const Event& e : noise) {
    double& last = last_event_[index(e.x, e.y)];
    if (e.t < last + config_.refractory_period) continue;
    last = e.t;
    out->push_back(e);
  }
}

}  // namespace e2vins
