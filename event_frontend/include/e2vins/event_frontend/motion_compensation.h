// IMU-assisted motion compensation of events: each event's
// undistorted bearing (per-pixel table from CameraModel::lift) is moved to
// the frame time with its time bin's camera motion and reprojected through
// the camera model, distortion included, so the result lives in the same
// distorted pixel grid as the features and the ground-truth masks. Events
// vote bilinearly into a count image C and a time-sum image S (sum of the
// normalized time (t - t_begin) / window); S / C is the mean-time image T.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "e2vins/common/camera_model.h"
#include "e2vins/event_frontend/event_buffer.h"

namespace e2vins {

// Camera motion from an event's time bin to the frame time, in the camera
// frame at the frame time: a static point X seen at time t is at
// R X + c at the frame time. c is the camera centre at t; it is multiplied
// by the inverse depth of the event's pixel.
struct CameraMotionBin {
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f c = Eigen::Vector3f::Zero();
};

// Builds the per-bin camera motions from body rotations R_b(t_end <- c_i),
// the extrinsic body_T_cam and, when given, the body velocity (body frame at
// t_end, held constant over the window). Without velocity c = 0.
std::vector<CameraMotionBin> cameraMotionBins(const std::vector<Eigen::Matrix3d>& body_rotations,
                                              const Eigen::Matrix4d& body_T_cam,
                                              const Eigen::Vector3d* body_velocity,
                                              double t_begin, double t_end);

class MotionCompensator {
 public:
  explicit MotionCompensator(std::shared_ptr<const CameraModel> camera);

  // Accumulates the events of (t_begin, t_end] warped to t_end into *count
  // and *time_sum (CV_32F, camera size, zeroed first). bins: camera motions of
  // equal-length bins over the window; empty = no compensation.
  // inverse_depth: either a CV_32F camera-size map (per pixel, 1/m) or empty
  // with constant_inverse_depth used for all events (0 = rotation only).
  // Returns the number of events that landed inside the image.
  size_t accumulate(const EventSpan& events, double t_begin, double t_end,
                    const std::vector<CameraMotionBin>& bins, const cv::Mat& inverse_depth,
                    float constant_inverse_depth, cv::Mat* count, cv::Mat* time_sum) const;

  const CameraModel& camera() const { return *camera_; }
  int width() const { return camera_->width(); }
  int height() const { return camera_->height(); }

 private:
  std::shared_ptr<const CameraModel> camera_;
  bool unit_z_ = true;           // every bearing has z = 1 (pinhole): store x, y only
  std::vector<float> bearings_;  // 2 or 3 floats per pixel; NaN where lift fails
};

}  // namespace e2vins
