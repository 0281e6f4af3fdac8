// Event-based dynamicity map, refined in three steps.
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
// 3. Calibration against the frame's own floor. Static texture leaves a
//    floor of evidence density that scales with how many pixels carry
//    events (scene texture, sensor, event rate); moving objects stand a few
//    times above it. With the floor F = a low quantile of B over the image
//    and half = max(min_density_half, floor_ratio F),
//      D = (B/half)^k / (1 + (B/half)^k),
//    a logistic in log B: near 0 on the floor, near 1 a few times above it.
//    (A fixed 1 - exp(-B/s) left moving features at D ~ 0.2 and could not
//    follow scenes of other event densities.) The event front end averages
//    B over consecutive frames before this step (moving objects persist,
//    event noise does not).
// 4. Frame gate. Step 3 alone always finds something: in a frame without
//    any mover the most textured static part still stands a few floors up
//    (in our level-none sequences 22 % of the static pixels got D > 0.5).
//    But there the upper tail of B stays low (99 % quantile within ~15
//    floors in nine frames out of ten), while a mover's core stands tens to
//    hundreds of floors above. So D is multiplied by
//      g = r^k_g / (1 + r^k_g),  r = (Q_top / F) / mover_gate_ratio,
//    Q_top the mover_gate_quantile of B: about 1 with a mover in view,
//    about 0 without one (mover_gate_ratio = 0 turns the gate off).
#pragma once

#include <vector>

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
  // The floor: this quantile of B over the image (moving objects cover
  // less than 3/4 of it almost always).
  double floor_quantile = 0.25;
  double floor_ratio = 3.5;          // D = 1/2 at this multiple of the floor
  double min_density_half = 1e-4;    // for nearly eventless frames
  double density_steepness = 4.0;    // k: D = 0.06 at half/2, 0.94 at 2 half
  // The frame gate (step 4).
  double mover_gate_quantile = 0.99;
  double mover_gate_ratio = 15.0;     // g = 1/2 where that quantile is this many floors
  double mover_gate_steepness = 8.0;  // k_g
};

// Quantiles of B over the image from one subsample of the pixels, in the
// order asked.
std::vector<double> densityQuantiles(const cv::Mat& density, const std::vector<double>& quantiles);

// g of step 4 from the frame's floor F and upper quantile Q_top.
double moverGate(double floor, double top, const DynamicityParams& params);

// count, time_sum: CV_32F from MotionCompensator::accumulate. time_variance:
// variance of the normalized event times of the window (1/12 for a uniform
// event rate). Writes the mean time image T (CV_32F, 0 where no events) and
// the evidence density B (CV_32F, >= 0). Returns the reference mean m (0.5
// if no pixel is valid).
double computeEvidenceDensity(const cv::Mat& count, const cv::Mat& time_sum,
                              const DynamicityParams& params, cv::Mat* mean_time, cv::Mat* density,
                              double time_variance = 1.0 / 12.0);

// The floor F: the given quantile of B, from a subsample of the pixels.
double densityFloor(const cv::Mat& density, double quantile);

// D = g (B/half)^k / (1 + (B/half)^k) with half from the floor, CV_32F in [0, 1].
void densityToDynamicity(const cv::Mat& density, const DynamicityParams& params, cv::Mat* dynamicity);

// Both steps for one frame without temporal averaging.
double computeDynamicity(const cv::Mat& count, const cv::Mat& time_sum,
                         const DynamicityParams& params, cv::Mat* mean_time, cv::Mat* dynamicity,
                         double time_variance = 1.0 / 12.0);

// Variance of (t - t_begin) / window over the events (1/12 if fewer than 2).
double normalizedTimeVariance(const EventSpan& events, double t_begin, double window);

}  // namespace e2vins
