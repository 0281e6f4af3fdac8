// V2E-like frames-to-events converter for image-only data (VIODE, EuRoC).
// Each frame becomes log intensity; between two frames the log intensity is
// interpolated linearly over a number of sub-samples and fed to the shared
// EventSynthesizer, which owns the pixel model (threshold spread, refractory
// period, leak and shot noise). ROS-free: nodes and tools wrap it.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "e2vins/common/config.h"
#include "e2vins/common/types.h"
#include "e2vins/event_frontend/event_synthesis.h"

namespace e2vins {

// How the log intensity travels between two frames:
//  kLinear: per-pixel straight line (cheap, V2E without slow motion); a moving
//           edge then fades in place over the whole interval;
//  kFlow:   dense optical flow (Farneback) between the frames; sub-samples
//           blend both frames warped along it, so edges move across pixels
//           as they did in the scene (V2E's slow-motion idea, without a network).
enum class FrameInterpolation { kLinear, kFlow };

class FramesToEvents {
 public:
  static constexpr int kDefaultSubsteps = 10;
  static constexpr int kMaxSubsteps = 200;
  static constexpr double kDefaultPacketLength = 0.01;  // s

  // substeps: sub-samples per frame interval (>= 1). With adaptive on, an
  // interval gets more of them when some pixel's log change is large, so that
  // no pixel moves by more than about one (smallest) threshold between two
  // sub-samples; capped at kMaxSubsteps.
  // Throws std::invalid_argument (one line) on a bad size, substeps or config.
  FramesToEvents(int width, int height, const EventSynthesisConfig& config,
                 int substeps = kDefaultSubsteps, bool adaptive = true,
                 FrameInterpolation interpolation = FrameInterpolation::kLinear);

  // Adds the frame taken at time t (s): CV_8UC1/CV_8UC3 (BGR), CV_16UC1 or
  // CV_32FC1 in [0,1]. The first frame only sets the references. Events of
  // (t_prev, t] are appended to *events sorted by time. Returns false with a
  // one-line *error (state unchanged) on a wrong type or size, or a time not
  // after the previous frame's.
  bool addFrame(const cv::Mat& frame, double t, std::vector<Event>* events, std::string* error);

  int width() const { return synthesizer_.width(); }
  int height() const { return synthesizer_.height(); }
  bool initialized() const { return synthesizer_.initialized(); }
  double lastFrameTime() const { return t_prev_; }
  // Sub-samples used for the last interval (0 before the second frame).
  int lastSubsteps() const { return last_substeps_; }
  const EventSynthesizer& synthesizer() const { return synthesizer_; }

  // Log intensity of a frame in one of the accepted formats; false with a
  // one-line *error for any other type.
  static bool frameToLogIntensity(const cv::Mat& frame, double log_eps, cv::Mat* log_intensity,
                                  std::string* error);

 private:
  int substepsFor(const cv::Mat& next, const cv::Mat& flow) const;

  EventSynthesizer synthesizer_;
  int substeps_;
  bool adaptive_;
  FrameInterpolation interpolation_;
  float min_threshold_;
  double t_prev_ = 0.0;
  int last_substeps_ = 0;
  cv::Mat prev_;       // log intensity of the previous frame
  cv::Mat prev_grey_;  // its 8-bit grey, for the optical flow
};

struct EventChunk {
  double stamp = 0.0;  // last event time, or the chunk end when empty
  std::vector<Event> events;
};

// Splits the time-sorted events of (t0, t1] into ceil((t1 - t0) / packet_length)
// equal consecutive chunks (so none is longer than packet_length). Empty
// chunks are kept, so a stream of them still marks the passing time.
std::vector<EventChunk> splitIntoPackets(const std::vector<Event>& events, double t0, double t1,
                                         double packet_length = FramesToEvents::kDefaultPacketLength);

}  // namespace e2vins
