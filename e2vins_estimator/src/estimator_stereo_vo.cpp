// Stereo visual odometry (imu: 0 with two cameras): the window is solved
// with the visual factors only. The first frame's stereo depths initialize
// it (world = that frame's body, or the pose where the last run left off
// after a reset), later frames start at a PnP pose on the window's
// landmarks, and the first window pose is held in the solve (estimator_solve.cpp).
#include "e2vins/estimator/estimator.h"

#include <cstdio>
#include <string>
#include <vector>

// After Eigen (estimator.h): OpenCV's Eigen helpers need it declared.
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace e2vins {
namespace {

// Features with a stereo depth the first frame needs.
constexpr int kMinStereoInitDepths = 20;
// Landmarks the PnP guess needs; with fewer the motion guess stays.
constexpr int kMinPnpLandmarks = 6;
// PnP inlier threshold (px).
constexpr double kPnpInlierPx = 3.0;
// Tracked features with a depth the newest frame needs after the solve:
// fewer leave its pose to a handful of points.
constexpr int kMinSolvedFeatures = 10;

// The body pose from a camera pose X_c = R_cw X_w + t_cw.
void bodyPoseOfCamera(const Eigen::Matrix3d& R_cw, const Eigen::Vector3d& t_cw, const WindowPoses& ex,
                      Eigen::Vector3d* p_wb, Eigen::Quaterniond* q_wb) {
  const Eigen::Matrix3d R_wc = R_cw.transpose();
  const Eigen::Vector3d p_wc = -R_wc * t_cw;
  const Eigen::Matrix3d R_wb = R_wc * ex.R_bc.transpose();
  *q_wb = Eigen::Quaterniond(R_wb).normalized();
  *p_wb = p_wc - R_wb * ex.t_bc;
}

}  // namespace

bool Estimator::appendVisualFrame(int slot, const FeatureFrame& frame, EstimatorResult* res) {
  if (slot >= 2) {
    // Constant velocity from the two frames before, for when PnP cannot place it.
    const double ratio = (window_.time(slot) - window_.time(slot - 1)) / (window_.time(slot - 1) - window_.time(slot - 2));
    const Eigen::Quaterniond step = window_.rotation(slot - 2).conjugate() * window_.rotation(slot - 1);
    const Eigen::Quaterniond turn = Eigen::Quaterniond::Identity().slerp(ratio, step);
    const Eigen::Vector3d p = window_.position(slot - 1) +
                              ratio * (window_.position(slot - 1) - window_.position(slot - 2));
    window_.setPose(slot, p, (window_.rotation(slot - 1) * turn).normalized());
  } else if (slot == 1) {
    window_.setPose(slot, window_.position(0), window_.rotation(0));
  }
  const bool keyframe = features_.addFrame(slot, frame, td_);
  window_.setAtRest(slot, false);
  res->at_rest = false;
  noteDynamicity(slot);
  if (!initialized_ || slot == 0) return keyframe;

  // PnP of the newest frame's observations of the landmarks triangulated so far.
  const WindowPoses poses = windowPosesForFeatures();
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (const auto& kv : features_.tracks()) {
    const FeatureTrack& f = kv.second;
    if (f.inv_depth <= 0 || f.endFrame() != slot || f.start_frame >= slot) continue;
    const Eigen::Vector3d P_w = FeatureManager::worldPoint(f, poses);
    object.emplace_back(P_w.x(), P_w.y(), P_w.z());
    image.emplace_back(f.obs.back().pt.x(), f.obs.back().pt.y());
  }
  if (static_cast<int>(object.size()) < kMinPnpLandmarks) return keyframe;
  // PnP starts at the motion guess.
  const Eigen::Matrix3d R_wc = poses.q[slot].toRotationMatrix() * poses.R_bc;
  const Eigen::Vector3d p_wc = poses.q[slot] * poses.t_bc + poses.p[slot];
  const Eigen::Matrix3d R_cw = R_wc.transpose();
  const Eigen::Vector3d t_cw = -R_cw * p_wc;
  cv::Mat R_cv, rvec, tvec;
  cv::eigen2cv(R_cw, R_cv);
  cv::Rodrigues(R_cv, rvec);
  cv::eigen2cv(t_cw, tvec);
  std::vector<int> inliers;
  bool ok = false;
  try {
    ok = cv::solvePnPRansac(object, image, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec, true, 100,
                            static_cast<float>(kPnpInlierPx / focalLength()), 0.99, inliers, cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception&) {
    ok = false;  // the previous pose stays the guess
  }
  if (!ok || static_cast<int>(inliers.size()) < kMinPnpLandmarks) return keyframe;
  cv::Rodrigues(rvec, R_cv);
  Eigen::Matrix3d R_cw_pnp;
  Eigen::Vector3d t_cw_pnp;
  cv::cv2eigen(R_cv, R_cw_pnp);
  cv::cv2eigen(tvec, t_cw_pnp);
  if (!R_cw_pnp.allFinite() || !t_cw_pnp.allFinite()) return keyframe;
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
  bodyPoseOfCamera(R_cw_pnp, t_cw_pnp, poses, &p, &q);
  window_.setPose(slot, p, q);
  return keyframe;
}

bool Estimator::initializeStereo(const FeatureFrame& frame, EstimatorResult* res) {
  // Only the newest frame starts the window: older ones were not enough.
  while (window_.newest() > 0) {
    features_.removeOldestNoDepth();
    window_.remove(0);
  }
  forgetWeightsOfLostFeatures();
  window_.setPose(0, visual_origin_p_, visual_origin_q_);
  features_.triangulate(windowPosesForFeatures());
  int depths = 0;
  for (const auto& kv : features_.tracks()) depths += kv.second.inv_depth > 0;
  res->init_attempted = true;
  res->init_attempt.t = frame.t;
  res->init_attempt.diagnostics.frames = 1;
  res->init_attempt.diagnostics.tracks = static_cast<int>(features_.tracks().size());
  char buf[160];
  if (depths < kMinStereoInitDepths) {
    std::snprintf(buf, sizeof(buf), "stereo initialization: %d features with a stereo depth (need %d)", depths,
                  kMinStereoInitDepths);
    res->init_attempt.diagnostics.refused_at = "stereo";
    res->init_attempt.message = buf;
    res->init_message = buf;
    for (auto& kv : features_.tracks()) kv.second.inv_depth = -1.0;
    return false;
  }
  std::snprintf(buf, sizeof(buf), "stereo initialization: %d features with a stereo depth", depths);
  res->init_attempt.message = buf;
  res->init_attempt.accepted = true;
  initialized_ = true;
  return true;
}

bool Estimator::detectVisualFailure(std::string* reason) {
  const int newest = window_.newest();
  if (newest == 0) return false;  // the initialization frame: its pose is the world's choice
  // Tracks the solved poses can now place count too (a PnP on a few stereo
  // points leaves the multi-view ones to the solve).
  features_.triangulate(windowPosesForFeatures());
  char buf[160];
  int solved = 0;
  for (const auto& kv : features_.tracks()) {
    const FeatureTrack& f = kv.second;
    solved += f.inv_depth > 0 && f.endFrame() == newest && f.start_frame < newest;
  }
  const Eigen::Map<const Eigen::Vector3d> p = window_.position(newest);
  if (!p.allFinite() || !window_.rotation(newest).coeffs().allFinite()) {
    std::snprintf(buf, sizeof(buf), "non-finite pose after the solve");
  } else if (features_.lastTrackedCount() < kMinSolvedFeatures) {
    std::snprintf(buf, sizeof(buf), "too few tracked features (%d < %d)", features_.lastTrackedCount(),
                  kMinSolvedFeatures);
  } else if (solved < kMinSolvedFeatures) {
    std::snprintf(buf, sizeof(buf), "too few tracked features with a depth (%d < %d)", solved, kMinSolvedFeatures);
  } else {
    return false;
  }
  *reason = buf;
  return true;
}

void Estimator::noteVisualState() {
  const int newest = window_.newest();
  visual_origin_p_ = window_.position(newest);
  visual_origin_q_ = window_.rotation(newest);
  if (newest == 0) return;
  const double dt = window_.time(newest) - window_.time(newest - 1);
  if (dt > 0)
    window_.setVelocity(newest, (window_.position(newest) - window_.position(newest - 1)) / dt);
}

}  // namespace e2vins
