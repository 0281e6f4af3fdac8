#include "e2vins/system/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "e2vins/estimator/dynamicity_weights.h"
#include "e2vins/estimator/estimator.h"
#include "e2vins/event_frontend/event_frontend.h"
#include "e2vins/event_frontend/feature_dynamicity.h"
#include "e2vins/feature_tracker/feature_tracker.h"
#include "e2vins/feature_tracker/stereo_image_buffer.h"
#include "e2vins/feature_tracker/stereo_matcher.h"

namespace e2vins {
namespace {

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Pipeline::Pipeline(const Config& config, RunOutputs* outputs, const PipelineOptions& options)
    : config_(config), outputs_(outputs), options_(options) {
  if (config_.cameras.empty() || !config_.cameras[0].model)
    throw std::invalid_argument(config_.source_file + ": no camera model for cam0");
  if (options_.run_front_ends) {
    tracker_ = std::make_unique<FeatureTracker>(config_, 0);
    init_motion_check_ = config_.init_motion_check == 2 ||
                         (config_.init_motion_check == 1 && config_.dynamicity_mode != DynamicityMode::kOff);
    if (config_.stereo()) {
      stereo_ = std::make_unique<StereoMatcher>(config_);
      right_images_ = std::make_unique<StereoImageBuffer>();
    }
    if (config_.hasEvents() && config_.dynamicity_mode == DynamicityMode::kEvents)
      events_ = std::make_unique<EventFrontend>(config_);
  }
  feature_dynamicity_ = std::make_unique<FeatureDynamicityTracker>(config_.event_momentum);
  EstimatorOptions estimator_options;
  estimator_options.deterministic = options_.deterministic;
  estimator_ = std::make_unique<Estimator>(config_, estimator_options);
  estimator_->setWeightUpdate(WeightRoundFn([this](const WeightRound& round,
                                                   std::map<int64_t, FeatureWeightState>* weights) {
    return updateFeatureWeights(round, weights);
  }));
  motion_snapshots_ = events_ != nullptr;
  back_end_ = std::make_unique<SerialWorker>(options_.overlap_back_end);
}

bool Pipeline::updateFeatureWeights(const WeightRound& round, std::map<int64_t, FeatureWeightState>* weights) {
  const WeightRoundOutcome outcome = applyWeightRound(round, config_, frame_has_events_, weights);
  if (outcome.guard_fired && !guard_logged_this_frame_) {
    guard_logged_this_frame_ = true;
    back_end_log_.push_back("weight guard: sum of weights below min_effective_features " +
        std::to_string(config_.min_effective_features) + ", lambda_static raised to " +
        std::to_string(outcome.lambda_static_used) + " for this window");
  }
  return solveAgain(round, outcome, config_);
}

Pipeline::~Pipeline() = default;

std::vector<Eigen::Vector3d> Pipeline::landmarks() const {
  back_end_->waitIdle();
  std::vector<Eigen::Vector3d> points;
  for (const auto& kv : estimator_->landmarks()) points.push_back(kv.second);
  return points;
}

std::vector<FeatureWeightRecord> Pipeline::weightRecords(const FeatureFrame& frame) const {
  std::vector<FeatureWeightRecord> records;
  const auto& weights = estimator_->featureWeights();
  for (const FeatureObservation& f : frame.features) {
    if (f.camera != 0) continue;
    FeatureWeightRecord record;
    record.feature_id = f.id;
    record.u = f.u;
    record.v = f.v;
    record.dynamicity = f.dynamicity;
    const auto it = weights.find(f.id);
    record.weight = it == weights.end() ? 1.0 : it->second.weight;
    records.push_back(record);
  }
  return records;
}

bool Pipeline::eventsExpected() const { return events_ && !events_given_up_; }

std::vector<std::string> Pipeline::takeLog() {
  std::vector<std::string> lines;
  lines.swap(log_);
  return lines;
}

bool Pipeline::takeImuRateState(TimedPose* pose, Eigen::Vector3d* velocity_world) {
  std::lock_guard<std::mutex> lock(back_end_mutex_);
  if (!imu_rate_state_.fresh) return false;
  imu_rate_state_.fresh = false;
  *pose = imu_rate_state_.pose;
  *velocity_world = imu_rate_state_.velocity;
  return true;
}

void Pipeline::resetAll(const std::string& reason) {
  // The frames already handed over finish first: nothing accepted is lost.
  back_end_->waitIdle();
  collectBackEnd();
  imu_for_back_end_.clear();
  frames_at_reset_ = frames_submitted_;
  last_init_log_t_ = -1e300;  // the back end is idle: its members are ours here
  init_attempts_unlogged_ = 0;
  {
    std::lock_guard<std::mutex> lock(back_end_mutex_);
    snapshots_.clear();
    imu_rate_state_.fresh = false;
  }
  log("reset: " + reason);
  ++stats_.resets;
  stats_.reset_reasons.push_back(reason);
  // restart(), not reset(): reset() keeps the IMU buffer and its last time,
  // so after a jump back every new sample would be refused.
  estimator_->restart();
  if (tracker_) tracker_->reset();
  tracker_gyro_.clear();
  last_published_t_ = -1.0;
  feature_dynamicity_->clear();
  if (events_) events_ = std::make_unique<EventFrontend>(config_);
  if (!pending_.empty()) stats_.dropped["image_discarded_by_reset"] += pending_.size();
  pending_.clear();
  // Waiting cam1 images stay: their stream notices a restart on its own, and
  // one may already be the first of the restarted stream.
  last_imu_t_ = last_event_t_ = -1.0;
  imu_admission_.restart();
  image_admission_.restart();
}

void Pipeline::addImu(const ImuSample& sample) {
  if (!config_.use_imu) return;  // imu: 0 (stereo visual odometry): an IMU on the bag stays unused
  std::string reason;
  const Admission admission = imu_admission_.check(sample, &reason);
  if (admission == Admission::kDrop) {
    ++stats_.dropped[reason];
    return;
  }
  if (admission == Admission::kTimeJumpBack) {
    resetAll("IMU time jumped back (bag restarted or looped)");
    imu_admission_.check(sample, &reason);
  } else if (last_imu_t_ >= 0 && sample.t - last_imu_t_ > options_.imu_gap_reset) {
    ++stats_.dropped["imu_gap_reset"];
    char what[96];
    std::snprintf(what, sizeof(what), "IMU gap of %.2f s (longer than %.2f s)", sample.t - last_imu_t_,
                  options_.imu_gap_reset);
    resetAll(what);
    imu_admission_.check(sample, &reason);
  } else if (last_imu_t_ >= 0 && sample.t - last_imu_t_ > options_.imu_gap_noted) {
    ++stats_.dropped["imu_gap_bridged_kept"];
  }
  // Saturated samples are kept; the admission counts them, summary.json too.
  const auto saturated = imu_admission_.counters().find("imu_saturated_kept");
  const uint64_t saturated_count = saturated == imu_admission_.counters().end() ? 0 : saturated->second;
  if (saturated_count > saturated_seen_) {
    stats_.dropped["imu_saturated_kept"] += saturated_count - saturated_seen_;
    saturated_seen_ = saturated_count;
  }
  ++stats_.imu_samples;
  last_imu_t_ = sample.t;
  if (options_.imu_rate_state) {
    back_end_->submit([this, sample] {
      estimator_->addImu(sample);
      if (!estimator_->latestStateValid()) return;
      std::lock_guard<std::mutex> lock(back_end_mutex_);
      imu_rate_state_.pose = estimator_->latestPose();
      imu_rate_state_.velocity = estimator_->latestVelocity();
      imu_rate_state_.fresh = true;
    });
  } else {
    imu_for_back_end_.push_back(sample);
  }
  if (init_motion_check_) tracker_gyro_.add(sample);
  if (events_) events_->addImu(sample);
}

void Pipeline::addEvents(const std::vector<Event>& events) {
  ++stats_.event_packets;
  if (!events_) return;
  if (events.empty()) {
    ++stats_.dropped["events_empty_packet"];
    return;
  }
  if (last_imu_t_ >= 0 && !(std::abs(events.front().t - last_imu_t_) <= options_.max_event_offset &&
                           std::abs(events.back().t - last_imu_t_) <= options_.max_event_offset)) {
    ++stats_.dropped["events_far_from_imu_time"];
    return;
  }
  const EventStats before = events_->stats();
  events_->addEvents(events);
  countEventBufferDrops(before, events_->stats());
  last_event_t_ = std::max(last_event_t_, events_->buffer().newestTime());
}

void Pipeline::countEventBufferDrops(const EventStats& before, const EventStats& after) {
  auto add = [this](const char* kind, uint64_t now, uint64_t then) {
    if (now > then) stats_.dropped[kind] += now - then;
  };
  add("events_out_of_sensor", after.out_of_sensor, before.out_of_sensor);
  add("events_backwards_time", after.backwards_time, before.backwards_time);
  add("events_not_finite_time", after.invalid_time, before.invalid_time);
  add("events_time_reset", after.time_resets, before.time_resets);
}

std::vector<FrameReport> Pipeline::addImage(double t, const cv::Mat& gray) {
  if (!tracker_) throw std::logic_error("Pipeline::addImage needs run_front_ends");
  ++stats_.images;
  std::string reason;
  const Admission admission = image_admission_.check(t, &reason);
  if (admission == Admission::kDrop) {
    ++stats_.dropped[reason];
    return {};
  }
  if (admission == Admission::kTimeJumpBack) {
    resetAll("image time jumped back (bag restarted or looped)");
    image_admission_.check(t, &reason);
  }
  if (!acceptImageSize(t, gray, "image", "image_wrong_size")) return {};
  if (stats_.first_frame_t < 0) stats_.first_frame_t = t;
  pending_.push_back({t, gray.clone(), cv::Mat()});
  return drain(false);
}

// A mono8 image of the configured size, else counted under `dropped_key` and logged.
bool Pipeline::acceptImageSize(double t, const cv::Mat& gray, const char* what, const char* dropped_key) {
  if (gray.type() == CV_8UC1 && gray.cols == config_.image_width && gray.rows == config_.image_height) return true;
  ++stats_.dropped[dropped_key];
  log(std::string(what) + " at t=" + std::to_string(t) + " dropped: " + std::to_string(gray.cols) + "x" +
      std::to_string(gray.rows) + " type " + std::to_string(gray.type()) + ", expected " +
      std::to_string(config_.image_width) + "x" + std::to_string(config_.image_height) + " mono8");
  return false;
}

std::vector<FrameReport> Pipeline::addRightImage(double t, const cv::Mat& gray) {
  if (!stereo_) throw std::logic_error("Pipeline::addRightImage needs a stereo config and run_front_ends");
  ++stats_.right_images;
  if (!acceptImageSize(t, gray, "cam1 image", "image1_wrong_size")) return {};
  if (!right_images_->addRight(t, gray.clone())) {
    ++stats_.dropped["image1_out_of_order"];
    return {};
  }
  return drain(false);
}

std::vector<FrameReport> Pipeline::finish() {
  std::vector<FrameReport> reports = drain(true);  // those finished while draining, then the rest
  if (right_images_) {
    right_images_->clear();  // nothing left to pair with
    countUnpairedRightImages();
  }
  back_end_->waitIdle();
  collectBackEnd();
  for (FrameReport& report : ready_) reports.push_back(std::move(report));
  ready_.clear();
  return reports;
}

std::vector<FrameReport> Pipeline::drain(bool flush) {
  while (!pending_.empty()) {
    PendingImage& next = pending_.front();
    const double newest = pending_.back().t;
    const bool imu_ready = !config_.use_imu || last_imu_t_ >= next.t;
    if (events_ && !events_given_up_ && last_event_t_ < 0 && stats_.first_frame_t >= 0 &&
        newest - stats_.first_frame_t > options_.events_absent_after) {
      events_given_up_ = true;
      stats_.events_absent = true;
      log("no events on " + config_.event_topic + " after " + std::to_string(options_.events_absent_after) +
          " s of frames: running on without events");
    }
    const bool events_ready = !eventsExpected() || last_event_t_ >= next.t ||
                              newest - next.t > options_.max_event_wait;
    const bool right_ready = !stereo_ || pairWithRightImage(&next, flush);
    if (!flush && !(imu_ready && events_ready && right_ready)) break;
    if (!imu_ready && last_imu_t_ < next.t) {
      // No IMU to reach this frame: at the end of a bag, or the IMU stopped.
      ++stats_.dropped["image_without_imu"];
      pending_.pop_front();
      continue;
    }
    processImage(next);
    pending_.pop_front();
  }
  if (right_images_) countUnpairedRightImages();
  collectBackEnd();
  std::vector<FrameReport> reports;
  reports.swap(ready_);
  return reports;
}

bool Pipeline::pairWithRightImage(PendingImage* image, bool flush) {
  if (image->right.empty()) image->right = right_images_->takeFor(image->t);
  if (!image->right.empty()) return true;
  return flush || !right_images_->mayStillArrive(image->t) ||
         pending_.back().t - image->t > options_.max_right_image_wait;
}

void Pipeline::countUnpairedRightImages() {
  const uint64_t unpaired = right_images_->takeDiscardedCount();
  if (unpaired > 0) stats_.dropped["image1_without_image0"] += unpaired;
}

void Pipeline::addStereoMatches(const PendingImage& image, FeatureFrame* frame) {
  if (image.right.empty()) return;  // counted when it was taken up
  try {
    const std::vector<FeatureObservation> matches = stereo_->match(image.gray, image.right, *frame);
    frame->features.insert(frame->features.end(), matches.begin(), matches.end());
    ++stats_.stereo_frames;
  } catch (const TrackerInputError& e) {
    ++stats_.dropped["image1_rejected_by_matcher_kept"];
    log(std::string("stereo part of the frame dropped: ") + e.what());
  }
}

MotionSnapshot Pipeline::snapshotForFrontEnd() {
  // Also bounds the frames in flight to two.
  back_end_->waitUntilUnfinished(1);
  if (!motion_snapshots_ || frames_submitted_ <= frames_at_reset_ + 1) return MotionSnapshot{};
  std::lock_guard<std::mutex> lock(back_end_mutex_);
  snapshots_.erase(snapshots_.begin(), snapshots_.lower_bound(frames_submitted_ - 1));
  return snapshots_.at(frames_submitted_ - 1);
}

void Pipeline::processImage(const PendingImage& image) {
  if (stereo_ && image.right.empty()) {
    ++stats_.dropped["image0_without_image1_kept"];
    if (!said_right_image_missing_) {
      said_right_image_missing_ = true;
      log("no cam1 image (" + config_.image1_topic + ") for the cam0 image at t=" + std::to_string(image.t) +
          ": tracked mono (counted as image0_without_image1_kept; said once)");
    }
  }
  const MotionSnapshot snapshot = snapshotForFrontEnd();
  const auto start = std::chrono::steady_clock::now();
  FrameReport report;
  report.t = image.t;
  report.timing.t = image.t;

  EventFrontendResult event_result;
  bool have_map = false;
  if (events_ && !events_given_up_) {
    const auto events_start = std::chrono::steady_clock::now();
    events_->setGyroBias(snapshot.initialized ? snapshot.gyro_bias : Eigen::Vector3d::Zero());
    const CameraModel* camera = config_.event_camera ? config_.event_camera.get() : config_.cameras[0].model.get();
    MotionHint hint;
    if (motionHintAt(snapshot, camera, image.t, &hint))
      events_->setMotionHint(hint.body_velocity, hint.median_depth, hint.feature_depths);
    else events_->clearMotionHint();
    event_result = events_->process(image.t);
    have_map = event_result.enough_events;
    report.timing.events_ms = millisecondsSince(events_start);
    if (have_map) {
      report.dynamicity = event_result.dynamicity;
      report.event_count = event_result.count;
    }
  }

  const auto tracker_start = std::chrono::steady_clock::now();
  FeatureFrame frame;
  // Maps without translation compensation (before the estimator's first
  // velocity) would keep new corners off the near static field.
  const bool map_may_veto = have_map && event_result.fully_compensated;
  // Before initialization the tracker keeps off tracks that move against
  // the camera's own motion (gyro rotation since its last published frame).
  Eigen::Matrix3d rotation;
  bool have_rotation = false;
  if (init_motion_check_ && !snapshot.initialized && last_published_t_ >= 0 && image.t > last_published_t_) {
    Eigen::Matrix3d body;
    if (tracker_gyro_.rotationBetween(last_published_t_, image.t, Eigen::Vector3d::Zero(), &body)) {
      const Eigen::Matrix3d R_bc = config_.cameras[0].body_T_cam.block<3, 3>(0, 0);
      rotation = R_bc.transpose() * body * R_bc;
      have_rotation = true;
    }
  }
  try {
    frame = tracker_->track(image.t, image.gray, map_may_veto ? &event_result.dynamicity : nullptr,
                            have_rotation ? &rotation : nullptr);
  } catch (const std::exception& e) {
    ++stats_.dropped["image_rejected_by_tracker"];
    log(std::string("frame dropped by the tracker: ") + e.what());
    return;
  }
  report.timing.tracker_ms = millisecondsSince(tracker_start);
  stats_.track_losses = tracker_->trackLosses();
  if (events_) events_->annotateFeatures(event_result, &frame);
  frame.dynamicity_may_veto = map_may_veto;
  if (!tracker_->publishThisFrame()) return;
  last_published_t_ = image.t;
  if (stereo_) {
    // Stereo matching is tracking work: its time goes into tracker_ms.
    const auto stereo_start = std::chrono::steady_clock::now();
    addStereoMatches(image, &frame);
    report.timing.tracker_ms += millisecondsSince(stereo_start);
  }
  submitToBackEnd(std::move(frame), std::move(report), millisecondsSince(start), have_map);
}

FrameReport Pipeline::processFeatures(FeatureFrame frame, const cv::Mat* dynamicity) {
  const auto start = std::chrono::steady_clock::now();
  FrameReport report;
  report.t = frame.t;
  report.timing.t = frame.t;
  std::string reason;
  const Admission admission = image_admission_.check(frame.t, &reason);
  if (admission == Admission::kDrop) {
    ++stats_.dropped[reason];
    return FrameReport{};
  }
  if (admission == Admission::kTimeJumpBack) {
    resetAll("feature time jumped back (bag restarted or looped)");
    image_admission_.check(frame.t, &reason);
  }
  ++stats_.images;
  if (stats_.first_frame_t < 0) stats_.first_frame_t = frame.t;
  const bool have_map = dynamicity && !dynamicity->empty();
  feature_dynamicity_->update(have_map ? *dynamicity : cv::Mat(), &frame);
  if (have_map) report.dynamicity = *dynamicity;
  submitToBackEnd(std::move(frame), std::move(report), millisecondsSince(start), false);
  back_end_->waitIdle();
  collectBackEnd();
  FrameReport newest = ready_.empty() ? FrameReport{} : std::move(ready_.back());
  ready_.clear();
  return newest;
}

void Pipeline::submitToBackEnd(FeatureFrame frame, FrameReport report, double front_end_ms,
                               bool write_dynamicity) {
  track_lifetimes_.addFrame(frame);
  std::vector<ImuSample> imu;
  imu.swap(imu_for_back_end_);
  const uint64_t number = ++frames_submitted_;
  back_end_->submit([this, imu = std::move(imu), frame = std::move(frame), report = std::move(report), number,
                     front_end_ms, write_dynamicity]() mutable {
    for (const ImuSample& sample : imu) estimator_->addImu(sample);
    BackEndOutcome outcome = runBackEnd(frame, std::move(report), front_end_ms, write_dynamicity);
    MotionSnapshot snapshot;
    if (motion_snapshots_) snapshot = takeMotionSnapshot(*estimator_);
    std::lock_guard<std::mutex> lock(back_end_mutex_);
    finished_.push_back(std::move(outcome));
    if (motion_snapshots_) snapshots_[number] = std::move(snapshot);
  });
}

Pipeline::BackEndOutcome Pipeline::runBackEnd(const FeatureFrame& frame, FrameReport report, double front_end_ms,
                                              bool write_dynamicity) {
  const auto start = std::chrono::steady_clock::now();
  BackEndOutcome outcome;
  frame_has_events_ = !report.dynamicity.empty();
  guard_logged_this_frame_ = false;
  const EstimatorResult result = estimator_->processFrame(frame);
  report.at_rest = result.at_rest;
  report.imu_noise_sigma_scale = result.imu_noise_sigma_scale;
  report.td = result.td;
  if (result.init_attempted) {
    report.init_attempted = true;
    report.init_refused_by_first_solve = result.init_attempt.diagnostics.refused_at == "first_solve";
    if (outputs_) outputs_->writeInitAttempt(initAttemptCsvRow(result.init_attempt));
    if (result.init_attempt.accepted || result.init_attempt.t - last_init_log_t_ >= 1.0) {
      std::string line = describeInitAttempt(result.init_attempt);
      if (init_attempts_unlogged_ > 0)
        line += " (" + std::to_string(init_attempts_unlogged_) + " refused attempts since the last line)";
      back_end_log_.push_back(line);
      last_init_log_t_ = result.init_attempt.t;
      init_attempts_unlogged_ = 0;
    } else {
      ++init_attempts_unlogged_;
    }
  }
  report.features = frame.features.size();
  report.initialized = result.initialized;
  report.timing.solve_ms = result.solve_ms;
  report.alternating_rounds = result.alternating_rounds;
  report.reset_reason = result.reset_reason;
  for (const auto& kv : estimator_->featureWeights()) report.weight_sum += kv.second.weight;
  if (result.pose_valid) {
    if (result.pose.p.allFinite() && result.pose.q.coeffs().allFinite()) {
      report.pose_valid = true;
      report.pose = result.pose;
      report.velocity = result.velocity;
      report.body_T_cam0 = estimator_->bodyTCam();
      if (outputs_) outputs_->writePose(result.pose);
    } else {
      outcome.pose_not_finite = true;
    }
    report.weights = weightRecords(frame);
    if (outputs_) outputs_->writeWeights(frame.t, report.weights);
  }
  report.timing.total_ms = front_end_ms + millisecondsSince(start);
  if (outputs_) {
    outputs_->writeTiming(report.timing);
    if (write_dynamicity) outputs_->writeDynamicity(report.t, report.dynamicity);
  }
  outcome.report = std::move(report);
  outcome.log.swap(back_end_log_);
  return outcome;
}

// One line whenever the correction has doubled or halved since the last.
void Pipeline::noteImuNoiseScale(double sigma_scale) {
  if (std::abs(std::log2(sigma_scale / logged_imu_noise_sigma_scale_)) >= 1.0) {
    logged_imu_noise_sigma_scale_ = sigma_scale;
    char line[160];
    std::snprintf(line, sizeof(line), "IMU noise: the window's residuals say the stated sigma x%.3g", sigma_scale);
    log(line);
  }
  stats_.imu_noise_sigma_scale = sigma_scale;
}

// With estimate_td, one line whenever the offset has moved 5 ms since the last.
void Pipeline::noteTd(double td) {
  stats_.td = td;
  if (!config_.estimate_td || (td_logged_ && std::abs(td - logged_td_) < 0.005)) return;
  td_logged_ = true;
  logged_td_ = td;
  char line[96];
  std::snprintf(line, sizeof(line), "camera-IMU time offset td now %.1f ms", td * 1000.0);
  log(line);
}

void Pipeline::collectBackEnd() {
  std::deque<BackEndOutcome> finished;
  {
    std::lock_guard<std::mutex> lock(back_end_mutex_);
    finished.swap(finished_);
  }
  for (BackEndOutcome& outcome : finished) {
    FrameReport& report = outcome.report;
    ++stats_.frames_processed;
    for (std::string& line : outcome.log) log(line);
    if (!report.reset_reason.empty()) {
      ++stats_.resets;
      stats_.reset_reasons.push_back(report.reset_reason);
      log("estimator reset: " + report.reset_reason);
    }
    if (report.init_attempted) ++stats_.init_attempts;
    if (report.at_rest) ++stats_.frames_at_rest;
    if (report.pose_valid) {
      noteImuNoiseScale(report.imu_noise_sigma_scale);
      noteTd(report.td);
    }
    if (report.init_refused_by_first_solve) ++stats_.init_refused_by_first_solve;
    if (report.initialized && !stats_.initialized) {
      stats_.initialized = true;
      stats_.init_t = report.t;
    }
    if (report.pose_valid || outcome.pose_not_finite) stats_.solve_ms.push_back(report.timing.solve_ms);
    if (outcome.pose_not_finite) ++stats_.dropped["pose_not_finite"];
    ready_.push_back(std::move(report));
  }
}

}  // namespace e2vins
