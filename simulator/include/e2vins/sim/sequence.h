// Drives one simulated sequence: trajectory, scene, IMU, frames, masks and
// events, all from the same world, handed to a sink in time order. Times
// given to the sink are sequence times (0 = start) of the true (IMU) clock;
// the sink adds the clock. A frame's camera stamp (the handheld profile's
// clock faults) comes with onTimedFrame.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "e2vins/common/camera_model.h"
#include "e2vins/common/types.h"
#include "e2vins/sim/imu_synth.h"
#include "e2vins/sim/layout.h"
#include "e2vins/sim/options.h"
#include "e2vins/sim/profile.h"
#include "e2vins/sim/renderer.h"
#include "e2vins/sim/scene.h"
#include "e2vins/sim/sensor_timing.h"
#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace sim {

class SequenceSink {
 public:
  virtual ~SequenceSink() = default;
  // truth: exact state at sample.t; acc_bias/gyr_bias: the biases in effect.
  virtual void onImu(const ImuSample& sample, const BodyState& truth, const Eigen::Vector3d& acc_bias,
                     const Eigen::Vector3d& gyr_bias) = 0;
  // image: bgr8 with noise; mask: 8-bit motion mask; rendered: noiseless render.
  virtual void onFrame(double t, const cv::Mat& image, const cv::Mat& mask, const RenderOutput& rendered) = 0;
  // --stereo only, right after onFrame at the same t: cam1's bgr8 image (its
  // own noise) and noiseless render. Mono sinks need not override it.
  virtual void onRightFrame(double /*t*/, const cv::Mat& /*image*/, const RenderOutput& /*rendered*/) {}
  // What the generator calls: the frame with its timing (number, true
  // exposure time of its middle row, the camera's stamp). By default the
  // true time goes on to onFrame / onRightFrame; a sink writing what the
  // camera delivers (the bag) takes the stamp.
  virtual void onTimedFrame(const FrameTime& time, const cv::Mat& image, const cv::Mat& mask,
                            const RenderOutput& rendered) {
    onFrame(time.t, image, mask, rendered);
  }
  virtual void onTimedRightFrame(const FrameTime& time, const cv::Mat& image, const RenderOutput& rendered) {
    onRightFrame(time.t, image, rendered);
  }
  // One packet of events in (t_end - packet length, t_end], sorted by time.
  virtual void onEvents(double t_end, const std::vector<Event>& events) = 0;
};

struct SequenceStats {
  size_t frames = 0, imu_samples = 0, event_samples = 0, packets = 0;
  size_t events = 0, on_events = 0;
  double mean_mask_fraction = 0.0, max_mask_fraction = 0.0;
  double path_length = 0.0;
  size_t frames_dropped = 0;                 // never handed to the sink
  double imu_dt_min = 0.0, imu_dt_max = 0.0;  // s between IMU samples
  double max_angular_rate = 0.0;             // rad/s, at the IMU samples
};

class SequenceGenerator {
 public:
  explicit SequenceGenerator(const SimOptions& options);

  // progress(t) is called about once per simulated second.
  SequenceStats run(SequenceSink* sink, const std::function<void(double)>& progress = {});

  const SimOptions& options() const { return options_; }
  const Layout& layout() const { return layout_; }
  const Trajectory& trajectory() const { return trajectory_; }
  const Scene& scene() const { return scene_; }
  std::shared_ptr<const PinholeCamera> camera() const { return camera_; }
  int substeps() const { return substeps_; }  // event samples per frame interval
  // What the handheld profile drew (null for the car).
  const HandheldSettings* handheld() const { return handheld_ ? &*handheld_ : nullptr; }
  static constexpr double kPacketLength = 0.01;  // s
  static constexpr double kImageNoise = 0.008;   // sigma of frame noise, intensity units

 private:
  SimOptions options_;
  Layout layout_;
  std::shared_ptr<const PinholeCamera> camera_;
  std::optional<HandheldSettings> handheld_;
  Trajectory trajectory_;
  Scene scene_;
  Renderer renderer_;
  std::optional<Renderer> right_renderer_;  // cam1, with --stereo only
  int substeps_;
};

}  // namespace sim
}  // namespace e2vins
