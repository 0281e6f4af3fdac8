#include "e2vins/event_frontend/event_frontend.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <time.h>

#include <opencv2/imgproc.hpp>

#include "e2vins/event_frontend/ego_displacement.h"

namespace e2vins {
namespace {

std::shared_ptr<const CameraModel> eventCameraOf(const Config& config) {
  if (config.event_camera) return config.event_camera;
  if (!config.cameras.empty() && config.cameras[0].model) return config.cameras[0].model;
  throw std::invalid_argument(config.source_file + ": event front end: no event camera model");
}

Eigen::Matrix4d eventExtrinsicOf(const Config& config) {
  return config.cameras.empty() ? Eigen::Matrix4d::Identity() : config.cameras[0].body_T_cam;
}

double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

EventFrontend::EventFrontend(const Config& config, const EventFrontendParams& params)
    : EventFrontend(eventCameraOf(config), eventExtrinsicOf(config), config.event_window,
                    config.event_momentum, params) {}

EventFrontend::EventFrontend(std::shared_ptr<const CameraModel> camera,
                             const Eigen::Matrix4d& body_T_cam, double event_window,
                             double event_momentum, const EventFrontendParams& params)
    : camera_(camera),
      body_T_cam_(body_T_cam),
      window_(event_window),
      params_(params),
      buffer_(camera ? camera->width() : 0, camera ? camera->height() : 0,
              std::max(params.buffer_retention, 2.0 * event_window)),
      gyro_(std::max(params.buffer_retention, 2.0 * event_window), params.max_imu_extrapolation),
      compensator_(camera),
      features_(event_momentum) {
  if (!(event_window > 0.0) || !std::isfinite(event_window))
    throw std::invalid_argument("event front end: event_window must be > 0");
  if (!(params.bin_dt > 0.0)) throw std::invalid_argument("event front end: bin_dt must be > 0");
}

void EventFrontend::setMotionHint(const Eigen::Vector3d& body_velocity, double median_depth) {
  setMotionHint(body_velocity, median_depth, {});
}

void EventFrontend::setMotionHint(const Eigen::Vector3d& body_velocity, double median_depth,
                                  const std::vector<FeatureDepth>& feature_depths) {
  if (!body_velocity.allFinite() || !std::isfinite(median_depth) || median_depth <= 0.0) {
    clearMotionHint();
    return;
  }
  has_motion_hint_ = true;
  body_velocity_ = body_velocity;
  median_inverse_depth_ = static_cast<float>(1.0 / median_depth);
  buildDepthMap(median_depth, feature_depths);
}

void EventFrontend::clearMotionHint() {
  has_motion_hint_ = false;
  inverse_depth_.release();
}

// Inverse depth per pixel from the nearest feature, on a coarse grid (cell
// centres) expanded to full size; the loop then reads it per event.
void EventFrontend::buildDepthMap(double median_depth,
                                  const std::vector<FeatureDepth>& feature_depths) {
  std::vector<FeatureDepth> usable;
  for (const FeatureDepth& f : feature_depths)
    if (std::isfinite(f.u) && std::isfinite(f.v) && std::isfinite(f.depth) && f.depth > 0.0)
      usable.push_back(f);
  if (usable.empty()) {
    inverse_depth_.release();
    return;
  }
  const int cell = std::max(1, params_.depth_grid_cell);
  const int w = camera_->width(), h = camera_->height();
  const int gw = (w + cell - 1) / cell, gh = (h + cell - 1) / cell;
  cv::Mat grid(gh, gw, CV_32F);
  for (int gy = 0; gy < gh; ++gy) {
    for (int gx = 0; gx < gw; ++gx) {
      const double cx = (gx + 0.5) * cell, cy = (gy + 0.5) * cell;
      double best = std::numeric_limits<double>::max(), depth = median_depth;
      for (const FeatureDepth& f : usable) {
        const double d2 = (f.u - cx) * (f.u - cx) + (f.v - cy) * (f.v - cy);
        if (d2 < best) {
          best = d2;
          depth = f.depth;
        }
      }
      grid.at<float>(gy, gx) = static_cast<float>(1.0 / depth);
    }
  }
  cv::Mat full;
  cv::resize(grid, full, cv::Size(gw * cell, gh * cell), 0, 0, cv::INTER_NEAREST);
  inverse_depth_ = full(cv::Rect(0, 0, w, h)).clone();
}

EventFrontendResult EventFrontend::process(double frame_time) {
  EventFrontendResult result;
  result.t = frame_time;
  const double t_begin = frame_time - window_;
  const EventSpan events = buffer_.window(t_begin, frame_time);
  result.events_in_window = events.size;

  const double cpu_start = threadCpuSeconds();
  const int nbins = std::max(1, static_cast<int>(std::ceil(window_ / params_.bin_dt - 1e-9)));
  std::vector<Eigen::Matrix3d> rotations;
  std::vector<CameraMotionBin> bins;
  if (gyro_.rotationsToEnd(t_begin, frame_time, nbins, gyro_bias_, &rotations)) {
    result.rotation_compensated = true;
    result.translation_compensated = has_motion_hint_ && params_.compensate_translation;
    bins = cameraMotionBins(rotations, body_T_cam_,
                            result.translation_compensated ? &body_velocity_ : nullptr, t_begin,
                            frame_time);
  }
  result.fully_compensated =
      result.rotation_compensated && (result.translation_compensated || !params_.compensate_translation);
  cv::Mat time_sum;
  const cv::Mat no_depth;
  const bool translate = result.translation_compensated;
  result.ego_displacement = egoDisplacement(*camera_, bins, translate ? inverse_depth_ : no_depth,
                                            translate ? median_inverse_depth_ : 0.0f);
  const double cpu_motion_done = threadCpuSeconds();
  result.events_in_image = compensator_.accumulate(
      events, t_begin, frame_time, bins, translate ? inverse_depth_ : no_depth,
      translate ? median_inverse_depth_ : 0.0f, &result.count, &time_sum);
  const double cpu_accumulation_done = threadCpuSeconds();
  result.enough_events = events.size >= params_.min_events;
  cv::Mat density;
  computeEvidenceDensity(result.count, time_sum, params_.dynamicity, &result.mean_time, &density,
                         normalizedTimeVariance(events, t_begin, window_));
  if (!result.enough_events) {
    density.setTo(0.0f);
    previous_density_.release();
  } else {
    // Moving objects persist from frame to frame, event noise does not.
    const double gap = frame_time - previous_t_;
    const double a = std::clamp(params_.temporal_smoothing, 0.0, 0.95);
    if (a > 0.0 && !previous_density_.empty() && previous_density_.size() == density.size() && gap > 0.0 &&
        gap <= params_.temporal_max_gap)
      cv::addWeighted(previous_density_, a, density, 1.0 - a, 0.0, density);
    previous_density_ = density;
    previous_t_ = frame_time;
  }
  densityToDynamicity(density, params_.dynamicity, &result.dynamicity);
  const double cpu_end = threadCpuSeconds();
  result.cpu_time.motion = cpu_motion_done - cpu_start;
  result.cpu_time.accumulation = cpu_accumulation_done - cpu_motion_done;
  result.cpu_time.dynamicity = cpu_end - cpu_accumulation_done;

  // The next frame's window starts after this one's.
  buffer_.discardUpTo(t_begin);
  result.stats = buffer_.stats();
  return result;
}

void EventFrontend::annotateFeatures(const EventFrontendResult& result, FeatureFrame* frame) {
  static const cv::Mat kNoMap;
  features_.update(result.enough_events ? result.dynamicity : kNoMap, frame);
}

}  // namespace e2vins
