// The whole E2-VINS chain in one process: admission checks, KLT tracker,
// event front end and estimator, fed in timestamp order. The offline runner
// drives it from a bag; the estimator node drives its back half (features
// and dynamicity maps arriving from the other nodes). ROS-free.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "e2vins/common/config.h"
#include "e2vins/common/input_checks.h"
#include "e2vins/common/types.h"
#include "e2vins/event_frontend/gyro_history.h"
#include "e2vins/feature_tracker/feature_tracker.h"
#include "e2vins/system/motion_snapshot.h"
#include "e2vins/system/pipeline_outputs.h"
#include "e2vins/system/track_lifetimes.h"
#include "e2vins/system/serial_worker.h"

namespace e2vins {

class Estimator;
struct FeatureWeightState;
struct WeightRound;
struct EventStats;
class EventFrontend;
struct FeatureDepth;
class FeatureTracker;
class StereoMatcher;
class StereoImageBuffer;
class FeatureDynamicityTracker;

struct PipelineOptions {
  bool deterministic = false;
  // The estimator solves a frame on its own thread while the front ends
  // work on the next images. Results are the same either way (the event
  // front end always uses the estimator state of one frame before), but
  // reports and the estimator's statistics arrive up to two frames later
  // (all of them by finish()).
  bool overlap_back_end = false;
  // false: back half only (the estimator node gets features and dynamicity
  // maps from the tracker and event front-end nodes).
  bool run_front_ends = true;
  // Each IMU sample goes to the estimator at once (not with the next frame),
  // so that the latest state propagated at IMU rate can be taken after each
  // sample (takeImuRateState); results are the same either way.
  bool imu_rate_state = false;
  // A frame waits at most this long (data time) for the events that cover it.
  double max_event_wait = 0.1;
  // Without any events for this long after the first frame, run on without
  // them (said once).
  double events_absent_after = 2.0;
  // IMU gaps longer than this are bridged by interpolation (counted); longer
  // than imu_gap_reset the states are not trusted and everything restarts.
  double imu_gap_noted = 0.1;
  double imu_gap_reset = 1.0;
  // Event packets this far (s) from the IMU clock are dropped: one stray
  // stamp would otherwise make every later event look backwards.
  double max_event_offset = 1.0;
  // Stereo: a left image waits at most this long (data time of the newer
  // left images) for its right image, then goes on mono (counted).
  double max_right_image_wait = 0.1;
};

// What happened to one processed frame, for logs and publishers.
struct FrameReport {
  double t = 0.0;
  bool initialized = false;
  bool pose_valid = false;
  TimedPose pose;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  // body <- cam0 in use at this frame (estimated with estimate_extrinsic).
  Eigen::Matrix4d body_T_cam0 = Eigen::Matrix4d::Identity();
  size_t features = 0;
  double weight_sum = 0.0;
  int alternating_rounds = 0;
  FrameTiming timing;
  std::string reset_reason;  // non-empty when the estimator reset on this frame
  bool at_rest = false;                      // the estimator saw a standstill since its previous frame
  bool init_attempted = false;               // the estimator tried to initialize on this frame
  bool init_refused_by_first_solve = false;  // ... and its first solve refused it
  double imu_noise_sigma_scale = 1.0;        // the estimator's correction of the stated IMU noise
  double td = 0.0;                           // camera-IMU time offset in use
  std::vector<FeatureWeightRecord> weights;
  cv::Mat dynamicity;        // CV_32F, empty without events
  cv::Mat event_count;       // CV_32F, empty without events
};

struct PipelineStats {
  uint64_t images = 0, frames_processed = 0, imu_samples = 0, event_packets = 0;
  // Stereo only: cam1 images accepted, and frames handed on with cam1 matches.
  uint64_t right_images = 0, stereo_frames = 0;
  uint64_t resets = 0;
  std::vector<std::string> reset_reasons;
  bool initialized = false;
  double first_frame_t = -1.0, init_t = -1.0;
  uint64_t init_attempts = 0, init_refused_by_first_solve = 0;
  TrackLosses track_losses;               // cam0 tracker's, by cause
  uint64_t frames_at_rest = 0;            // standstill frames (zero-velocity updates)
  double imu_noise_sigma_scale = 1.0;     // latest correction of the stated IMU noise sigma
  double td = 0.0;                        // latest camera-IMU time offset (s)
  DropCounters dropped;  // by kind; repaired/kept-but-noted kinds end in _kept
  bool events_absent = false;  // an event topic was configured but never delivered
  std::vector<double> solve_ms;
};

class Pipeline {
 public:
  // outputs may be null (no files). Throws std::invalid_argument on a config
  // it cannot run (e.g. no camera model).
  Pipeline(const Config& config, RunOutputs* outputs, const PipelineOptions& options = {});
  ~Pipeline();

  void addImu(const ImuSample& sample);
  // gray: CV_8UC1 of the configured size. Frames wait until IMU (and events)
  // cover them; returns the reports of the frames the estimator finished
  // since the last call (in frame order).
  std::vector<FrameReport> addImage(double t, const cv::Mat& gray);
  // Stereo configs only (std::logic_error otherwise): the cam1 image of the
  // same stamp (within 1 ms) as a cam0 image given to addImage, in either
  // order. Its features are matched into it on published frames and added
  // as camera 1 observations. A cam0 image whose cam1 image does not come
  // goes on mono ("image0_without_image1_kept"); a cam1 image without its
  // cam0 image is dropped ("image1_without_image0").
  std::vector<FrameReport> addRightImage(double t, const cv::Mat& gray);
  void addEvents(const std::vector<Event>& events);
  // Processes what is still waiting (end of the bag) and returns every
  // report not returned yet.
  std::vector<FrameReport> finish();

  // Back half only (estimator node): a frame of tracked features plus an
  // optional dynamicity map (CV_32F, D in [0,1]) of the same time.
  FrameReport processFeatures(FeatureFrame frame, const cv::Mat* dynamicity);

  // With overlap_back_end, the estimator's part (frames, resets, solve
  // times) covers the frames whose reports were returned.
  const PipelineStats& stats() const { return stats_; }
  TrackLifeSummary trackLives() const { return track_lifetimes_.summary(); }
  // Triangulated landmarks of the window, world frame (for the point cloud).
  std::vector<Eigen::Vector3d> landmarks() const;
  void countDrop(const std::string& kind) { ++stats_.dropped[kind]; }
  const Config& config() const { return config_; }
  bool eventsExpected() const;
  // Log lines (warnings said once, resets) produced since the last call.
  std::vector<std::string> takeLog();
  // With imu_rate_state: the estimator's latest state propagated to the
  // newest IMU sample it has (body pose, world-frame velocity), if it is
  // initialized and the state is new since the last call.
  bool takeImuRateState(TimedPose* pose, Eigen::Vector3d* velocity_world);

 private:
  struct PendingImage {
    double t;
    cv::Mat gray;
    cv::Mat right;  // stereo: the cam1 image once paired; empty otherwise
  };
  // A frame's results from the estimator, for the caller's thread to count.
  struct BackEndOutcome {
    FrameReport report;
    bool pose_not_finite = false;
    std::vector<std::string> log;
  };
  std::vector<FrameReport> drain(bool flush);
  // Stereo: pairs the oldest waiting image with its right image; false while
  // that one may still come.
  bool pairWithRightImage(PendingImage* image, bool flush);
  // Right images the buffer discarded unpaired go into the drop counters.
  void countUnpairedRightImages();
  void processImage(const PendingImage& image);
  // Adds the camera 1 matches of a published frame (stereo with a right image).
  void addStereoMatches(const PendingImage& image, FeatureFrame* frame);
  // Hands a frame (with the IMU since the last one) to the estimator.
  void submitToBackEnd(FeatureFrame frame, FrameReport report, double front_end_ms, bool write_dynamicity);
  // Runs on the back end's thread.
  BackEndOutcome runBackEnd(const FeatureFrame& frame, FrameReport report, double front_end_ms,
                            bool write_dynamicity);
  // Counts finished frames into stats_ and the log; their reports go to ready_.
  void collectBackEnd();
  void noteImuNoiseScale(double sigma_scale);
  void noteTd(double td);
  // The estimator state the front ends of the next image may use: that of
  // the frame before the newest one handed over (waits for it).
  MotionSnapshot snapshotForFrontEnd();
  void resetAll(const std::string& reason);
  void countEventBufferDrops(const EventStats& before, const EventStats& after);
  void log(const std::string& line) { log_.push_back(line); }
  bool acceptImageSize(double t, const cv::Mat& gray, const char* what, const char* dropped_key);
  // Step (b) of the alternating optimization; true: solve the states again.
  bool updateFeatureWeights(const WeightRound& round, std::map<int64_t, FeatureWeightState>* weights);
  std::vector<FeatureWeightRecord> weightRecords(const FeatureFrame& frame) const;

  Config config_;
  RunOutputs* outputs_;
  PipelineOptions options_;
  std::unique_ptr<FeatureTracker> tracker_;
  // Gyroscope for the tracker's motion check before initialization, and the
  // time of the tracker's last published frame (negative: none yet).
  GyroHistory tracker_gyro_;
  double last_published_t_ = -1.0;
  bool init_motion_check_ = false;  // the config enables it for this mode
  std::unique_ptr<StereoMatcher> stereo_;               // stereo with front ends only
  std::unique_ptr<StereoImageBuffer> right_images_;     // with stereo_
  bool said_right_image_missing_ = false;
  std::unique_ptr<EventFrontend> events_;
  std::unique_ptr<FeatureDynamicityTracker> feature_dynamicity_;  // back-half path
  std::unique_ptr<Estimator> estimator_;
  ImuAdmission imu_admission_;
  FrameTimeAdmission image_admission_{"image"};
  std::deque<PendingImage> pending_;
  double last_imu_t_ = -1.0, last_event_t_ = -1.0;
  bool events_given_up_ = false;
  uint64_t saturated_seen_ = 0;  // admission's saturated count already in stats_
  PipelineStats stats_;
  std::vector<std::string> log_;
  std::vector<FrameReport> ready_;  // reports not yet returned

  // Back end: everything below is touched by its thread only, except where
  // guarded by back_end_mutex_.
  std::vector<ImuSample> imu_for_back_end_;  // caller's side, handed over with the next frame
  uint64_t frames_submitted_ = 0, frames_at_reset_ = 0;
  bool motion_snapshots_ = false;  // the event front end uses them
  bool frame_has_events_ = false;
  bool guard_logged_this_frame_ = false;
  // Refused initialization attempts go to the log at most once a second.
  double last_init_log_t_ = -1e300;
  double logged_imu_noise_sigma_scale_ = 1.0;
  double logged_td_ = 0.0;
  bool td_logged_ = false;
  TrackLifetimes track_lifetimes_;  // of the frames handed to the back end
  int init_attempts_unlogged_ = 0;
  std::vector<std::string> back_end_log_;
  std::mutex back_end_mutex_;
  std::deque<BackEndOutcome> finished_;             // guarded
  std::map<uint64_t, MotionSnapshot> snapshots_;     // guarded; by frame number
  struct ImuRateState {
    TimedPose pose;
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
    bool fresh = false;
  } imu_rate_state_;                                 // guarded
  // Last: its thread uses the members above, so it is joined first.
  std::unique_ptr<SerialWorker> back_end_;
};

}  // namespace e2vins
