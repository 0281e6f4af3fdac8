// Event-based dynamicity map (DESIGN.md §3), refined in three steps.
//
// 1. Per-pixel evidence. After compensation the static world is sharp and
//    its events are spread over the whole window, so at a static pixel the
//    mean time T(x) stays near the window's reference mean m up to sampling
//    noise of variance var_t / C(x). Whatever moves on its own is smeared
//    into time ramps (recent where it is now, old where it was), so T(x)
//    departs from m by far more. The count-weighted squared deviation,
//    normalized by the time variance (a chi-square, ~1 when static), is
//    pooled over a small neighbourhood and shrunk where few pixels support it:
//      R(x) = sum_nb C (T - m)^2 / var_t  /  (sum_nb min(C, 1) + prior)
//    and E = (sigmoid(gain (R - offset)) - sigmoid(-gain offset)) / (1 - sigmoid(-gain offset)),
//    0 where there are no events. (The signed paper metric, T - m alone,
//    marks only the leading half of each smeared edge.)
// 2. Spatial support. Events are sparse (a fraction of an event per pixel
//    per window), so one pixel's evidence is noisy, while a moving object is
//    a blob with many evidence pixels. The evidence density
//      B = Gaussian(E, sigma = spread * image width)
//    rewards clusters of evidence and also reaches the object's pixels
//    that carry no events. It is 0 far from any event.
// 3. Calibration. D = 1 - exp(-B / density_scale) in [0, 1]. The event
//    front end averages B over consecutive frames before this step
//    (moving objects persist, event noise does not).
#pragma once

#include <opencv2/core.hpp>

#include "e2vins/event_frontend/event_buffer.h"

namespace e2vins {

struct DynamicityParams {
  double min_count = 1.0;       // C >= this: pixel enters the reference mean m
  int smooth_radius = 1;        // half-size of the evidence neighbourhood (pixels)
  double prior_pixels = 4.0;    // shrinkage: pixels' worth of "static" evidence
  double min_support = 0.5;     // events in the neighbourhood below which E = 0
  double gain = 3.0;
  double offset = 2.0;          // R at which E is about one half
  double spread = 0.035;        // Gaussian sigma of the evidence density, fraction of the width
  double density_scale = 0.02;  // B at which D = 1 - 1/e
};

// count, time_sum: CV_32F from MotionCompensator::accumulate. time_variance:
// variance of the normalized event times of the window (1/12 for a uniform
// event rate). Writes the mean time image T (CV_32F, 0 where no events) and
// the evidence density B (CV_32F, >= 0). Returns the reference mean m (0.5
// if no pixel is valid).
double computeEvidenceDensity(const cv::Mat& count, const cv::Mat& time_sum,
                              const DynamicityParams& params, cv::Mat* mean_time, cv::Mat* density,
                              double time_variance = 1.0 / 12.0);

// D = 1 - exp(-B / density_scale), CV_32F in [0, 1].
void densityToDynamicity(const cv::Mat& density, const DynamicityParams& params, cv::Mat* dynamicity);

// Both steps for one frame without temporal averaging.
double computeDynamicity(const cv::Mat& count, const cv::Mat& time_sum,
                         const DynamicityParams& params, cv::Mat* mean_time, cv::Mat* dynamicity,
                         double time_variance = 1.0 / 12.0);

// Variance of (t - t_begin) / window over the events (1/12 if fewer than 2).
double normalizedTimeVariance(const EventSpan& events, double t_begin, double window);

}  // namespace e2vins
