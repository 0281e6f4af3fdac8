#include "e2vins/estimator/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "e2vins/estimator/dynamicity_weights.h"
#include "e2vins/estimator/estimator.h"
#include "e2vins/event_frontend/event_frontend.h"
#include "e2vins/event_frontend/feature_dynamicity.h"
#include "e2vins/feature_tracker/feature_tracker.h"

namespace e2vins {
namespace {

// Weight change below which re-solving the states would gain nothing.
constexpr double kWeightChangeToResolve = 0.02;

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
    if (config_.hasEvents() && config_.dynamicity_mode == DynamicityMode::kEvents)
      events_ = std::make_unique<EventFrontend>(config_);
  }
  feature_dynamicity_ = std::make_unique<FeatureDynamicityTracker>(config_.event_momentum);
  EstimatorOptions estimator_options;
  estimator_options.deterministic = options_.deterministic;
  estimator_ = std::make_unique<Estimator>(config_, estimator_options);
  estimator_->setWeightUpdate([this](const std::map<int64_t, double>& costs,
                                     std::map<int64_t, FeatureWeightState>* weights) {
    return updateFeatureWeights(costs, weights);
  });
}

bool Pipeline::updateFeatureWeights(const std::map<int64_t, double>& costs,
                                    std::map<int64_t, FeatureWeightState>* weights) {
  std::vector<int64_t> ids;
  std::vector<FeatureWeightInput> inputs;
  for (const auto& kv : costs) {
    const FeatureWeightState& state = (*weights)[kv.first];
    FeatureWeightInput input;
    input.residual_cost = kv.second;
    input.dynamicity = state.dynamicity;
    input.has_event_evidence = frame_has_events_;
    input.previous_weight = state.weight;
    input.times_optimized = state.times_optimized;
    ids.push_back(kv.first);
    inputs.push_back(input);
  }
  const WeightUpdate update = updateWeights(inputs, weightPriorsFor(config_), config_.min_effective_features);
  if (update.guard_fired && !guard_logged_this_frame_) {
    guard_logged_this_frame_ = true;
    log("weight guard: sum of weights below min_effective_features " +
        std::to_string(config_.min_effective_features) + ", lambda_static raised to " +
        std::to_string(update.lambda_static_used) + " for this window");
  }
  double largest_change = 0.0;
  for (size_t i = 0; i < ids.size(); ++i) {
    double& weight = (*weights)[ids[i]].weight;
    largest_change = std::max(largest_change, std::abs(update.weights[i] - weight));
    weight = update.weights[i];
  }
  // Another solve only pays when the weights moved.
  return largest_change > kWeightChangeToResolve;
}

Pipeline::~Pipeline() = default;

std::vector<Eigen::Vector3d> Pipeline::landmarks() const {
  std::vector<Eigen::Vector3d> points;
  for (const auto& kv : estimator_->landmarks()) points.push_back(kv.second);
  return points;
}

bool Pipeline::motionHint(Eigen::Vector3d* body_velocity, double* median_depth) const {
  if (!estimator_->initialized()) return false;
  const TimedPose pose = estimator_->latestPose();
  *body_velocity = pose.q.conjugate() * estimator_->latestVelocity();
  const Eigen::Matrix4d body_T_cam = estimator_->bodyTCam();
  const Eigen::Quaterniond q_wc = pose.q * Eigen::Quaterniond(Eigen::Matrix3d(body_T_cam.topLeftCorner<3, 3>()));
  const Eigen::Vector3d p_wc = pose.p + pose.q * body_T_cam.topRightCorner<3, 1>();
  std::vector<double> depths;
  for (const auto& kv : estimator_->landmarks()) {
    const double depth = (q_wc.conjugate() * (kv.second - p_wc)).z();
    if (depth > 0.1) depths.push_back(depth);
  }
  if (depths.size() < 5) return false;
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  *median_depth = depths[depths.size() / 2];
  return true;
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

void Pipeline::resetAll(const std::string& reason) {
  log("reset: " + reason);
  ++stats_.resets;
  stats_.reset_reasons.push_back(reason);
  estimator_->reset();
  if (tracker_) tracker_->reset();
  feature_dynamicity_->clear();
  if (events_) events_ = std::make_unique<EventFrontend>(config_);
  pending_.clear();
  last_imu_t_ = last_event_t_ = -1.0;
  imu_admission_.restart();
  image_admission_.restart();
}

void Pipeline::addImu(const ImuSample& sample) {
  std::string reason;
  const Admission admission = imu_admission_.check(sample, &reason);
  if (admission == Admission::kDrop) {
    ++stats_.dropped[reason];
    return;
  }
  if (admission == Admission::kTimeJumpBack) {
    resetAll("IMU time jumped back (bag restarted or looped)");
    imu_admission_.check(sample, &reason);
  }
  ++stats_.imu_samples;
  last_imu_t_ = sample.t;
  estimator_->addImu(sample);
  if (events_) events_->addImu(sample);
}

void Pipeline::addEvents(const std::vector<Event>& events) {
  ++stats_.event_packets;
  if (!events_) return;
  if (events.empty()) {
    ++stats_.dropped["events_empty_packet"];
    return;
  }
  events_->addEvents(events);
  last_event_t_ = std::max(last_event_t_, events.back().t);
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
  if (gray.type() != CV_8UC1 || gray.cols != config_.image_width || gray.rows != config_.image_height) {
    ++stats_.dropped["image_wrong_size"];
    log("image at t=" + std::to_string(t) + " dropped: " + std::to_string(gray.cols) + "x" +
        std::to_string(gray.rows) + " type " + std::to_string(gray.type()) + ", expected " +
        std::to_string(config_.image_width) + "x" + std::to_string(config_.image_height) + " mono8");
    return {};
  }
  if (stats_.first_frame_t < 0) stats_.first_frame_t = t;
  pending_.push_back({t, gray.clone()});
  return drain(false);
}

std::vector<FrameReport> Pipeline::finish() { return drain(true); }

std::vector<FrameReport> Pipeline::drain(bool flush) {
  std::vector<FrameReport> reports;
  while (!pending_.empty()) {
    const PendingImage& next = pending_.front();
    const double newest = pending_.back().t;
    const bool imu_ready = last_imu_t_ >= next.t;
    if (events_ && !events_given_up_ && last_event_t_ < 0 && stats_.first_frame_t >= 0 &&
        newest - stats_.first_frame_t > options_.events_absent_after) {
      events_given_up_ = true;
      log("no events on " + config_.event_topic + " after " + std::to_string(options_.events_absent_after) +
          " s of frames: running on without events");
    }
    const bool events_ready = !eventsExpected() || last_event_t_ >= next.t ||
                              newest - next.t > options_.max_event_wait;
    if (!flush && !(imu_ready && events_ready)) break;
    if (!imu_ready && last_imu_t_ < next.t) {
      // No IMU to reach this frame: at the end of a bag, or the IMU stopped.
      ++stats_.dropped["image_without_imu"];
      pending_.pop_front();
      continue;
    }
    FrameReport report = processImage(next);
    pending_.pop_front();
    if (report.t > 0) reports.push_back(std::move(report));
  }
  return reports;
}

FrameReport Pipeline::processImage(const PendingImage& image) {
  const auto start = std::chrono::steady_clock::now();
  FrameReport report;
  report.t = image.t;
  report.timing.t = image.t;

  EventFrontendResult event_result;
  bool have_map = false;
  if (events_ && !events_given_up_) {
    const auto events_start = std::chrono::steady_clock::now();
    events_->setGyroBias(estimator_->initialized() ? estimator_->latestGyroBias() : Eigen::Vector3d::Zero());
    Eigen::Vector3d body_velocity;
    double median_depth = 0.0;
    if (motionHint(&body_velocity, &median_depth)) events_->setMotionHint(body_velocity, median_depth);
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
  try {
    frame = tracker_->track(image.t, image.gray, have_map ? &event_result.dynamicity : nullptr);
  } catch (const std::exception& e) {
    ++stats_.dropped["image_rejected_by_tracker"];
    log(std::string("frame dropped by the tracker: ") + e.what());
    return FrameReport{};
  }
  report.timing.tracker_ms = millisecondsSince(tracker_start);
  if (events_) events_->annotateFeatures(event_result, &frame);
  if (!tracker_->publishThisFrame()) return FrameReport{};

  report = runEstimator(std::move(frame), std::move(report));
  report.timing.total_ms = millisecondsSince(start);
  if (outputs_) {
    outputs_->writeTiming(report.timing);
    if (have_map) outputs_->writeDynamicity(image.t, event_result.dynamicity);
  }
  return report;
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
  report = runEstimator(std::move(frame), std::move(report));
  report.timing.total_ms = millisecondsSince(start);
  if (outputs_) outputs_->writeTiming(report.timing);
  return report;
}

FrameReport Pipeline::runEstimator(FeatureFrame frame, FrameReport report) {
  frame_has_events_ = !report.dynamicity.empty();
  guard_logged_this_frame_ = false;
  const EstimatorResult result = estimator_->processFrame(frame);
  ++stats_.frames_processed;
  report.features = frame.features.size();
  report.initialized = result.initialized;
  report.timing.solve_ms = result.solve_ms;
  report.alternating_rounds = result.alternating_rounds;
  for (const auto& kv : estimator_->featureWeights()) report.weight_sum += kv.second.weight;
  if (!result.reset_reason.empty()) {
    report.reset_reason = result.reset_reason;
    ++stats_.resets;
    stats_.reset_reasons.push_back(result.reset_reason);
    log("estimator reset: " + result.reset_reason);
  }
  if (result.initialized && !stats_.initialized) {
    stats_.initialized = true;
    stats_.init_t = frame.t;
  }
  if (result.pose_valid) {
    stats_.solve_ms.push_back(result.solve_ms);
    if (result.pose.p.allFinite() && result.pose.q.coeffs().allFinite()) {
      report.pose_valid = true;
      report.pose = result.pose;
      report.velocity = result.velocity;
      if (outputs_) outputs_->writePose(result.pose);
    } else {
      ++stats_.dropped["pose_not_finite"];
    }
    report.weights = weightRecords(frame);
    if (outputs_) outputs_->writeWeights(frame.t, report.weights);
  }
  return report;
}

}  // namespace e2vins
