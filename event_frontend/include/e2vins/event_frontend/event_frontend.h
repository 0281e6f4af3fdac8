// The event front end for one event camera: buffers events and gyroscope
// samples, and per frame time t_k motion-compensates the events of
// (t_k - event_window, t_k] and turns them into count, mean-time and
// dynamicity images. ROS-free; the node and the offline runner
// feed it the same way.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "e2vins/common/config.h"
#include "e2vins/common/types.h"
#include "e2vins/event_frontend/dynamicity_map.h"
#include "e2vins/event_frontend/event_buffer.h"
#include "e2vins/event_frontend/feature_dynamicity.h"
#include "e2vins/event_frontend/gyro_history.h"
#include "e2vins/event_frontend/motion_compensation.h"

namespace e2vins {

// Tuning that is not part of the YAML config; the defaults are the tested ones.
struct EventFrontendParams {
  double bin_dt = 5e-4;              // s, one rotation per bin
  size_t min_events = 500;           // fewer in the window: no dynamicity map
  double buffer_retention = 2.0;     // s of events kept at most
  double max_imu_extrapolation = 0.02;  // s
  bool compensate_translation = true;   // when a motion hint is set
  int depth_grid_cell = 8;           // px, cell of the nearest-feature depth map
  // Weight of the previous frames' evidence density in the running average
  // (0 = none); frames further apart than temporal_max_gap restart it.
  double temporal_smoothing = 0.6;
  double temporal_max_gap = 0.2;     // s
  DynamicityParams dynamicity;
};

// A sparse depth sample for translation compensation: a feature's pixel in
// the event camera and its depth along the optical axis.
struct FeatureDepth {
  double u = 0.0, v = 0.0;
  double depth = 0.0;  // m, > 0
};

// CPU time of this thread spent in the stages of one process() call, s.
struct EventFrontendStageTimes {
  double motion = 0.0;       // bin rotations from the gyro, camera motions, ego displacement
  double accumulation = 0.0; // per-event warp and bilinear votes into C and S
  double dynamicity = 0.0;   // time variance, evidence density, smoothing, D
};

struct EventFrontendResult {
  double t = 0.0;              // frame time t_k
  cv::Mat count;               // CV_32F compensated count image C
  cv::Mat mean_time;           // CV_32F T in [0, 1], 0 where no events
  cv::Mat dynamicity;          // CV_32F D in [0, 1]; all 0 unless enough_events
  cv::Mat ego_displacement;    // CV_32F px the ego-motion moves static points over the window; empty if unknown
  size_t events_in_window = 0;
  size_t events_in_image = 0;  // after the warp
  bool enough_events = false;
  bool rotation_compensated = false;     // IMU covered the window
  bool translation_compensated = false;  // a motion hint was used
  // Rotation and, unless compensate_translation is off, translation: only
  // such a map may veto features (tracker seeding, initialization).
  bool fully_compensated = false;
  EventStats stats;            // buffer counters so far
  EventFrontendStageTimes cpu_time;
};

class EventFrontend {
 public:
  // Uses config.event_camera (falling back to cam0's model), cam0's
  // body_T_cam, event_window and event_momentum. Throws
  // std::invalid_argument when there is no camera model.
  explicit EventFrontend(const Config& config, const EventFrontendParams& params = {});
  EventFrontend(std::shared_ptr<const CameraModel> camera, const Eigen::Matrix4d& body_T_cam,
                double event_window, double event_momentum,
                const EventFrontendParams& params = {});

  void addEvents(const std::vector<Event>& packet) { buffer_.addPacket(packet); }
  void addEvents(const Event* events, size_t count) { buffer_.addPacket(events, count); }
  void addImu(const ImuSample& sample) { gyro_.add(sample); }
  void setGyroBias(const Eigen::Vector3d& bias) { gyro_bias_ = bias; }

  // Translation compensation: body velocity (m/s, body frame at the frame
  // time) and the median scene depth (m). Optional per-pixel depth from the
  // nearest feature replaces the median where features are given.
  void setMotionHint(const Eigen::Vector3d& body_velocity, double median_depth);
  void setMotionHint(const Eigen::Vector3d& body_velocity, double median_depth,
                     const std::vector<FeatureDepth>& feature_depths);
  void clearMotionHint();

  // Images for frame time t_k. Events up to t_k are then no longer kept.
  EventFrontendResult process(double frame_time);

  // Per-feature dynamicity from a result (empty/insufficient result: tracks
  // keep their last value) into frame->features[i].dynamicity.
  void annotateFeatures(const EventFrontendResult& result, FeatureFrame* frame);

  const EventStats& stats() const { return buffer_.stats(); }
  const EventBuffer& buffer() const { return buffer_; }
  const GyroHistory& gyro() const { return gyro_; }
  double window() const { return window_; }
  const EventFrontendParams& params() const { return params_; }

 private:
  void buildDepthMap(double median_depth, const std::vector<FeatureDepth>& feature_depths);

  std::shared_ptr<const CameraModel> camera_;
  Eigen::Matrix4d body_T_cam_;
  double window_;
  EventFrontendParams params_;
  EventBuffer buffer_;
  GyroHistory gyro_;
  MotionCompensator compensator_;
  FeatureDynamicityTracker features_;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  bool has_motion_hint_ = false;
  Eigen::Vector3d body_velocity_ = Eigen::Vector3d::Zero();
  float median_inverse_depth_ = 0.0f;
  cv::Mat inverse_depth_;  // CV_32F per pixel, empty: use the median
  cv::Mat previous_density_;  // running average of the evidence density B
  double previous_t_ = -1e300;
};

}  // namespace e2vins
