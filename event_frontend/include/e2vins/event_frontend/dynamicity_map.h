// Event-based dynamicity map (DESIGN.md §3), refined. After compensation the
// static world is sharp and its events are spread over the whole window, so
// at a static pixel the event times do not depend on where the pixel is: the
// mean time T(x) stays near the window's reference mean m up to sampling
// noise of variance var_t / C(x). Whatever moves on its own is smeared into
// time ramps (recent where it is now, old where it was), so T(x) departs
// from m by far more than that noise. Per pixel the squared deviation
// rho(x) = T(x) - m is weighted by its count and normalized by the time
// variance (a chi-square per pixel, ~1 when static), pooled over a small
// neighbourhood and shrunk where few pixels support it:
//   R(x) = sum_nb C (T - m)^2 / var_t  /  (sum_nb min(C, 1) + prior)
// and D = (sigmoid(gain (R - offset)) - sigmoid(-gain offset)) / (1 - sigmoid(-gain offset)),
// so D is in [0, 1], 0 where there are no events. The signed paper metric
// (T - m alone) marks only the leading half of each smeared edge and misses
// textured interiors; this one scores the whole smear.
#pragma once

#include <opencv2/core.hpp>

#include "e2vins/event_frontend/event_buffer.h"

namespace e2vins {

struct DynamicityParams {
  double min_count = 1.0;       // C >= this: pixel enters the reference mean m
  int smooth_radius = 3;        // half-size of the neighbourhood (pixels)
  double prior_pixels = 4.0;    // shrinkage: pixels' worth of "static" evidence
  double min_support = 0.5;     // events in the neighbourhood below which D = 0
  double gain = 8.0;
  double offset = 0.6;          // R at which D is about one half
};

// count, time_sum: CV_32F from MotionCompensator::accumulate. time_variance:
// variance of the normalized event times of the window (1/12 for a uniform
// event rate). Writes the mean time image T (CV_32F, 0 where no events) and
// D (CV_32F in [0, 1]). Returns the reference mean m (0.5 if no pixel is valid).
double computeDynamicity(const cv::Mat& count, const cv::Mat& time_sum,
                         const DynamicityParams& params, cv::Mat* mean_time, cv::Mat* dynamicity,
                         double time_variance = 1.0 / 12.0);

// Variance of (t - t_begin) / window over the events (1/12 if fewer than 2).
double normalizedTimeVariance(const EventSpan& events, double t_begin, double window);

}  // namespace e2vins
