// V2E-like frames-to-events converter for image-only data (VIODE, EuRoC).
// Each frame becomes log intensity; between two frames the log intensity is
// sampled at sub-steps (along dense optical flow, or per pixel on a straight
// line) and fed to the shared EventSynthesizer, which owns the pixel model
// (threshold spread, refractory period, leak and shot noise). The image is
// cut into tiles, each with its own synthesizer and number of sub-steps, so
// that fast-moving parts get fine sampling without paying for it on the
// slow ones. ROS-free: nodes and tools wrap it.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "e2vins/common/config.h"
#include "e2vins/common/types.h"
#include "e2vins/event_frontend/event_synthesis.h"
#include "e2vins/event_frontend/flow_interpolation.h"

namespace e2vins {

// How the log intensity travels between two frames:
//  kFlow:   dense optical flow (DIS) between the frames; sub-samples blend
//           both frames warped along it, so edges move across pixels as they
//           did in the scene and events carry their timing (see
//           flow_interpolation.h);
//  kLinear: per-pixel straight line (cheaper, V2E without slow motion); a
//           moving edge then fades in place over the whole interval, which
//           blurs the event timing the dynamicity map reads.
enum class FrameInterpolation { kLinear, kFlow };

class FramesToEvents {
 public:
  static constexpr int kDefaultSubsteps = 3;
  static constexpr int kMaxSubsteps = 200;
  static constexpr int kTileSize = 64;                   // px, side of a tile
  static constexpr double kDefaultPacketLength = 0.01;  // s
  static constexpr double kDefaultFlowStep = 6.0;       // px of motion per sub-sample (flow mode)
  static constexpr double kFlowQuantile = 0.98;         // of a tile's flow lengths, sets its sub-samples

  // substeps: sub-samples per frame interval (>= 1). With adaptive on, this
  // is the floor, and a tile gets more of them where needed, capped at
  // kMaxSubsteps: in flow mode one per flow step of its motion; in linear
  // mode enough that no pixel's log intensity moves by more than about one
  // (smallest) threshold between two sub-samples.
  // Throws std::invalid_argument (one line) on a bad size, substeps or config.
  FramesToEvents(int width, int height, const EventSynthesisConfig& config,
                 int substeps = kDefaultSubsteps, bool adaptive = true,
                 FrameInterpolation interpolation = FrameInterpolation::kFlow);

  // Adds the frame taken at time t (s): CV_8UC1/CV_8UC3 (BGR), CV_16UC1 or
  // CV_32FC1 in [0,1]. The first frame only sets the references. Events of
  // (t_prev, t] are appended to *events sorted by time (ties: row, column).
  // Returns false with a one-line *error (state unchanged) on a wrong type
  // or size, or a time not after the previous frame's.
  bool addFrame(const cv::Mat& frame, double t, std::vector<Event>* events, std::string* error);

  int width() const { return width_; }
  int height() const { return height_; }
  bool initialized() const { return initialized_; }
  double lastFrameTime() const { return t_prev_; }
  // Sub-samples of the last interval (0 before the second frame): the most
  // any tile used, and the mean over pixels.
  int lastSubsteps() const { return last_substeps_; }
  double lastMeanSubsteps() const { return last_mean_substeps_; }
  // Contrast thresholds of pixel (x, y).
  float thresholdOn(int x, int y) const;
  float thresholdOff(int x, int y) const;
  const EventSynthesisConfig& config() const { return config_; }
  // Flow mode, adaptive: px of motion per sub-sample (> 0; default
  // kDefaultFlowStep). Throws std::invalid_argument otherwise.
  void setFlowStep(double pixels);

  // Log intensity of a frame in one of the accepted formats; false with a
  // one-line *error for any other type.
  static bool frameToLogIntensity(const cv::Mat& frame, double log_eps, cv::Mat* log_intensity,
                                  std::string* error);

 private:
  struct Tile {
    cv::Rect region;
    EventSynthesizer synthesizer;
  };
  const Tile& tileAt(int x, int y) const;
  int substepsFor(const Tile& tile, const cv::Mat& next) const;
  // Runs one tile over the interval, appending its events (frame coordinates).
  bool convertTile(Tile* tile, const cv::Mat& next, double t, std::vector<Event>* events, std::string* error);

  int width_, height_;
  EventSynthesisConfig config_;
  std::vector<Tile> tiles_;  // row-major, kTileSize apart
  int tiles_per_row_;
  int substeps_;
  bool adaptive_;
  FrameInterpolation interpolation_;
  float min_threshold_;
  double flow_step_ = kDefaultFlowStep;
  FlowInterpolator flow_;
  bool initialized_ = false;
  double t_prev_ = 0.0;
  int last_substeps_ = 0;
  double last_mean_substeps_ = 0.0;
  cv::Mat prev_;       // log intensity of the previous frame
  cv::Mat prev_grey_;  // its 8-bit grey, for the optical flow
  std::vector<Event> tile_events_;  // scratch of convertTile and the sort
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
