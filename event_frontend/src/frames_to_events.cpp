#include "e2vins/event_frontend/frames_to_events.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace e2vins {
namespace {

// 8-bit grey of an accepted frame (its log intensity was already checked).
cv::Mat greyOf(const cv::Mat& frame) {
  cv::Mat grey = frame;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  if (grey.depth() == CV_8U) return grey.clone();
  cv::Mat out;
  grey.convertTo(out, CV_8U, grey.depth() == CV_16U ? 1.0 / 257.0 : 255.0);
  return out;
}

// Log intensity at fraction a of the way from l0 to l1 along flow (l0 -> l1):
// both frames are warped to the intermediate time and blended.
void flowBlend(const cv::Mat& l0, const cv::Mat& l1, const cv::Mat& flow, double a, cv::Mat* out) {
  cv::Mat map0(flow.size(), CV_32FC2), map1(flow.size(), CV_32FC2);
  const float fa = static_cast<float>(a), fb = static_cast<float>(1.0 - a);
  for (int y = 0; y < flow.rows; ++y) {
    const cv::Vec2f* f = flow.ptr<cv::Vec2f>(y);
    cv::Vec2f* m0 = map0.ptr<cv::Vec2f>(y);
    cv::Vec2f* m1 = map1.ptr<cv::Vec2f>(y);
    for (int x = 0; x < flow.cols; ++x) {
      m0[x] = cv::Vec2f(x - fa * f[x][0], y - fa * f[x][1]);
      m1[x] = cv::Vec2f(x + fb * f[x][0], y + fb * f[x][1]);
    }
  }
  cv::Mat w0, w1;
  cv::remap(l0, w0, map0, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::remap(l1, w1, map1, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::addWeighted(w0, 1.0 - a, w1, a, 0.0, *out);
}

}  // namespace

FramesToEvents::FramesToEvents(int width, int height, const EventSynthesisConfig& config, int substeps,
                               bool adaptive, FrameInterpolation interpolation)
    : synthesizer_(width, height, config), substeps_(substeps), adaptive_(adaptive),
      interpolation_(interpolation) {
  if (substeps < 1 || substeps > kMaxSubsteps) {
    throw std::invalid_argument("frames to events: substeps must be in [1, " + std::to_string(kMaxSubsteps) +
                                "], got " + std::to_string(substeps));
  }
  // The smallest per-pixel threshold bounds how far one sub-sample may move.
  float min_threshold = 1e9f;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      min_threshold = std::min({min_threshold, synthesizer_.thresholdOn(x, y), synthesizer_.thresholdOff(x, y)});
    }
  }
  // Spread tails would otherwise force the cap on every interval.
  min_threshold_ = std::max(min_threshold, static_cast<float>(0.5 * std::min(config.threshold_pos, config.threshold_neg)));
}

bool FramesToEvents::frameToLogIntensity(const cv::Mat& frame, double log_eps, cv::Mat* log_intensity,
                                         std::string* error) {
  const int type = frame.type();
  if (type == CV_8UC1 || type == CV_8UC3 || type == CV_32FC1) {
    *log_intensity = EventSynthesizer::toLogIntensity(frame, log_eps);
    return true;
  }
  if (type == CV_16UC1) {
    cv::Mat unit;
    frame.convertTo(unit, CV_32F, 1.0 / 65535.0);
    *log_intensity = EventSynthesizer::toLogIntensity(unit, log_eps);
    return true;
  }
  if (error) {
    *error = "frames to events: unsupported frame type " + std::to_string(type) + " with " +
             std::to_string(frame.channels()) + " channels (want 8-bit grey/BGR, 16-bit grey or float grey)";
  }
  return false;
}

int FramesToEvents::substepsFor(const cv::Mat& next, const cv::Mat& flow) const {
  if (!adaptive_) return substeps_;
  const double max_change = cv::norm(next, prev_, cv::NORM_INF);
  if (!std::isfinite(max_change)) return kMaxSubsteps;
  int needed = static_cast<int>(std::ceil(max_change / min_threshold_));
  if (!flow.empty()) {
    // Along a flow the change is a moving edge: about one pixel per sub-sample.
    double max_flow = 0.0;
    cv::Mat magnitude;
    std::vector<cv::Mat> parts;
    cv::split(flow, parts);
    cv::magnitude(parts[0], parts[1], magnitude);
    cv::minMaxLoc(magnitude, nullptr, &max_flow);
    needed = std::max(substeps_, static_cast<int>(std::ceil(max_flow)));
  }
  return std::clamp(needed, substeps_, kMaxSubsteps);
}

bool FramesToEvents::addFrame(const cv::Mat& frame, double t, std::vector<Event>* events, std::string* error) {
  if (frame.cols != width() || frame.rows != height()) {
    if (error) {
      *error = "frames to events: frame is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
               ", expected " + std::to_string(width()) + "x" + std::to_string(height());
    }
    return false;
  }
  if (!std::isfinite(t) || (initialized() && !(t > t_prev_))) {
    if (error) {
      *error = "frames to events: frame time " + std::to_string(t) + " is not after the previous frame's (" +
               std::to_string(t_prev_) + ")";
    }
    return false;
  }
  cv::Mat next;
  if (!frameToLogIntensity(frame, synthesizer_.config().log_eps, &next, error)) return false;

  const bool use_flow = interpolation_ == FrameInterpolation::kFlow;
  cv::Mat grey = use_flow ? greyOf(frame) : cv::Mat();
  if (!initialized()) {
    if (!synthesizer_.addSample(next, t, events, error)) return false;
    prev_ = next;
    prev_grey_ = grey;
    t_prev_ = t;
    return true;
  }

  cv::Mat flow;
  if (use_flow) {
    // Pyramid deep enough for tens of pixels per frame interval.
    cv::calcOpticalFlowFarneback(prev_grey_, grey, flow, 0.5, 4, 21, 3, 5, 1.1, 0);
  }
  const int n = substepsFor(next, flow);
  const double t0 = t_prev_;
  cv::Mat blend;
  for (int k = 1; k <= n; ++k) {
    const double a = static_cast<double>(k) / n;
    // The last sub-sample is the frame itself, at exactly its time.
    if (k == n) {
      blend = next;
    } else if (use_flow) {
      flowBlend(prev_, next, flow, a, &blend);
    } else {
      cv::addWeighted(prev_, 1.0 - a, next, a, 0.0, blend);
    }
    const double tk = k == n ? t : t0 + a * (t - t0);
    // Sub-sample times only grow, and the size and type match: cannot fail.
    if (!synthesizer_.addSample(blend, tk, events, error)) return false;
  }
  prev_ = next;
  prev_grey_ = grey;
  t_prev_ = t;
  last_substeps_ = n;
  return true;
}

std::vector<EventChunk> splitIntoPackets(const std::vector<Event>& events, double t0, double t1,
                                         double packet_length) {
  std::vector<EventChunk> chunks;
  if (!(t1 > t0) || !(packet_length > 0.0)) {
    if (!events.empty()) chunks.push_back(EventChunk{events.back().t, events});
    return chunks;
  }
  // Slack for stamps near 1.6e9 s (0.24 us resolution): 0.05 s / 0.01 s gives 5 chunks, not 6.
  const int n = std::max(1, static_cast<int>(std::ceil((t1 - t0) / packet_length - 1e-3)));
  chunks.resize(n);
  auto begin = events.begin();
  for (int k = 0; k < n; ++k) {
    const double end = k + 1 == n ? t1 : t0 + (t1 - t0) * (k + 1) / n;
    auto split = k + 1 == n ? events.end()
                            : std::upper_bound(begin, events.end(), end,
                                               [](double t, const Event& e) { return t < e.t; });
    chunks[k].events.assign(begin, split);
    chunks[k].stamp = chunks[k].events.empty() ? end : chunks[k].events.back().t;
    begin = split;
  }
  return chunks;
}

}  // namespace e2vins
