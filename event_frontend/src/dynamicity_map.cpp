#include "e2vins/event_frontend/dynamicity_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "e2vins/event_frontend/event_buffer.h"

namespace e2vins {
namespace {

// Step 1 of the header: per-pixel evidence E in [0, 1].
cv::Mat pixelEvidence(const cv::Mat& count, const cv::Mat& mean_time, float reference,
                      const DynamicityParams& params, double time_variance) {
  const int w = count.cols, h = count.rows;
  const float inv_var = static_cast<float>(1.0 / std::max(1e-4, time_variance));
  cv::Mat chi2(h, w, CV_32F), occupancy(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    const float* c = count.ptr<float>(y);
    const float* t = mean_time.ptr<float>(y);
    float* q = chi2.ptr<float>(y);
    float* o = occupancy.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const float d = t[x] - reference;
      q[x] = c[x] * d * d * inv_var;
      o[x] = std::min(c[x], 1.0f);
    }
  }
  const int k = 2 * std::max(0, params.smooth_radius) + 1;
  cv::Mat chi2_sum, occupancy_sum, count_sum;
  const cv::Size box(k, k);
  cv::boxFilter(chi2, chi2_sum, CV_32F, box, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::boxFilter(occupancy, occupancy_sum, CV_32F, box, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::boxFilter(count, count_sum, CV_32F, box, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);

  const float gain = static_cast<float>(params.gain);
  const float offset = static_cast<float>(params.offset);
  const float prior = static_cast<float>(std::max(0.0, params.prior_pixels));
  const float support = static_cast<float>(params.min_support);
  const float floor = 1.0f / (1.0f + std::exp(gain * offset));  // sigmoid at R = 0
  const float scale = 1.0f / (1.0f - floor);
  cv::Mat evidence(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    const float* q = chi2_sum.ptr<float>(y);
    const float* o = occupancy_sum.ptr<float>(y);
    const float* n = count_sum.ptr<float>(y);
    float* e = evidence.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      if (n[x] < support || o[x] <= 0.0f) {
        e[x] = 0.0f;
        continue;
      }
      const float r = q[x] / (o[x] + prior);
      const float s = 1.0f / (1.0f + std::exp(-gain * (r - offset)));
      e[x] = std::clamp((s - floor) * scale, 0.0f, 1.0f);
    }
  }
  return evidence;
}

// Step 2: Gaussian of sigma px, computed on a coarser grid (the result is
// smooth anyway) so a wide kernel stays cheap.
cv::Mat wideGaussian(const cv::Mat& image, double sigma) {
  if (!(sigma > 0.3)) return image.clone();
  const int factor = std::max(1, static_cast<int>(sigma / 3.0));
  cv::Mat small, blurred, full;
  if (factor > 1)
    cv::resize(image, small, cv::Size(std::max(1, image.cols / factor), std::max(1, image.rows / factor)), 0, 0,
               cv::INTER_AREA);
  else
    small = image;
  const double s = sigma * small.cols / image.cols;
  cv::GaussianBlur(small, blurred, cv::Size(0, 0), s, s, cv::BORDER_REFLECT);
  if (factor == 1) return blurred;
  cv::resize(blurred, full, image.size(), 0, 0, cv::INTER_LINEAR);
  return full;
}

}  // namespace

double normalizedTimeVariance(const EventSpan& events, double t_begin, double window) {
  if (events.size < 2 || !(window > 0.0)) return 1.0 / 12.0;
  double sum = 0.0, sum2 = 0.0;
  for (const Event& e : events) {
    const double s = (e.t - t_begin) / window;
    sum += s;
    sum2 += s * s;
  }
  const double n = static_cast<double>(events.size);
  const double mean = sum / n;
  return std::max(1e-4, sum2 / n - mean * mean);
}

double computeEvidenceDensity(const cv::Mat& count, const cv::Mat& time_sum,
                              const DynamicityParams& params, cv::Mat* mean_time, cv::Mat* density,
                              double time_variance) {
  if (count.type() != CV_32F || time_sum.type() != CV_32F || count.size() != time_sum.size())
    throw std::invalid_argument("computeDynamicity: count and time_sum must be CV_32F, same size");
  const int w = count.cols, h = count.rows;
  mean_time->create(h, w, CV_32F);

  // Reference m: mean time of the events at well-supported pixels (sharp
  // static structure carries most events).
  double valid_count = 0.0, valid_time = 0.0;
  for (int y = 0; y < h; ++y) {
    const float* c = count.ptr<float>(y);
    const float* s = time_sum.ptr<float>(y);
    float* t = mean_time->ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      t[x] = c[x] > 1e-6f ? s[x] / c[x] : 0.0f;
      if (c[x] >= params.min_count) {
        valid_count += c[x];
        valid_time += s[x];
      }
    }
  }
  const double reference = valid_count > 0.0 ? valid_time / valid_count : 0.5;
  const cv::Mat evidence =
      pixelEvidence(count, *mean_time, static_cast<float>(reference), params, time_variance);
  *density = wideGaussian(evidence, std::max(0.0, params.spread) * w);
  cv::max(*density, 0.0, *density);  // interpolation never goes below 0, but be sure
  return reference;
}

std::vector<double> densityQuantiles(const cv::Mat& density, const std::vector<double>& quantiles) {
  // Every 4th pixel of every 4th row: these are smooth, frame-wide properties.
  std::vector<float> sample;
  sample.reserve(static_cast<size_t>((density.rows / 4 + 1) * (density.cols / 4 + 1)));
  for (int y = 0; y < density.rows; y += 4) {
    const float* b = density.ptr<float>(y);
    for (int x = 0; x < density.cols; x += 4) sample.push_back(b[x]);
  }
  std::vector<double> values(quantiles.size(), 0.0);
  if (sample.empty()) return values;
  for (size_t i = 0; i < quantiles.size(); ++i) {
    const size_t k =
        std::min(sample.size() - 1, static_cast<size_t>(std::clamp(quantiles[i], 0.0, 1.0) * sample.size()));
    std::nth_element(sample.begin(), sample.begin() + k, sample.end());
    values[i] = sample[k];
  }
  return values;
}

double densityFloor(const cv::Mat& density, double quantile) { return densityQuantiles(density, {quantile})[0]; }

double moverGate(double floor, double top, const DynamicityParams& params) {
  if (!(params.mover_gate_ratio > 0.0)) return 1.0;
  if (!(top > 0.0)) return 0.0;
  if (!(floor > 0.0)) return 1.0;  // evidence on less than the floor's share of the image: all of it stands out
  const double r = std::pow(top / floor / params.mover_gate_ratio, std::max(0.1, params.mover_gate_steepness));
  return std::isfinite(r) ? r / (1.0 + r) : 1.0;
}

void densityToDynamicity(const cv::Mat& density, const DynamicityParams& params, cv::Mat* dynamicity) {
  const std::vector<double> levels = densityQuantiles(density, {params.floor_quantile, params.mover_gate_quantile});
  const double floor = levels[0];
  const float gate = static_cast<float>(moverGate(floor, levels[1], params));
  const float half = static_cast<float>(std::max({params.min_density_half, params.floor_ratio * floor, 1e-12}));
  const float steepness = static_cast<float>(std::max(0.1, params.density_steepness));
  dynamicity->create(density.size(), CV_32F);
  for (int y = 0; y < density.rows; ++y) {
    const float* b = density.ptr<float>(y);
    float* d = dynamicity->ptr<float>(y);
    for (int x = 0; x < density.cols; ++x) {
      // A logistic in log B: (B / half)^k / (1 + (B / half)^k).
      const float ratio = b[x] > 0.0f ? std::pow(b[x] / half, steepness) : 0.0f;
      d[x] = gate * (std::isfinite(ratio) ? ratio / (1.0f + ratio) : 1.0f);
    }
  }
}

double computeDynamicity(const cv::Mat& count, const cv::Mat& time_sum,
                         const DynamicityParams& params, cv::Mat* mean_time, cv::Mat* dynamicity,
                         double time_variance) {
  cv::Mat density;
  const double reference = computeEvidenceDensity(count, time_sum, params, mean_time, &density, time_variance);
  densityToDynamicity(density, params, dynamicity);
  return reference;
}

}  // namespace e2vins
