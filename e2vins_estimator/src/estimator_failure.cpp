// The estimator's checks of a solve: failure detection (biases, jumps, the
// IMU contradicting vision), the slow estimate of the reprojection noise and
// the removal of features and stereo matches that do not fit.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "e2vins/estimator/estimator.h"
#include "e2vins/estimator/imu_consistency.h"
#include "e2vins/estimator/so3.h"
#include "e2vins/estimator/window_residuals.h"

namespace e2vins {
namespace {

// Failure-detection thresholds.
constexpr double kMaxAccBias = 2.5;      // m/s^2
constexpr double kMaxGyroBias = 1.0;     // rad/s
constexpr double kMaxPositionJump = 2.0; // m between IMU prediction and solve
// Vision correcting the IMU prediction by more than this means they disagree:
// a gyro fault, not motion (normal corrections stay below a few degrees).
constexpr double kMaxRotationJump = 15.0 * M_PI / 180.0;
constexpr int kMinTrackedFeatures = 5;

// After each solve, features whose mean reprojection error exceeds this
// (pixels) are dropped from the window (mode off only: with dynamicity
// weights, large residuals are what the weights judge). The same limit marks
// a feature as not fitting the solved states for the IMU-vs-vision check.
constexpr double kOutlierReprojectionPx = 3.0;
// With a noisier camera the limits are this many times the typical mean
// error instead: at 2 px pixel noise the typical feature is off by 2.5 px,
// and a fixed 3 px limit dropped a third of the static features and read
// the rest as the IMU contradicting vision (resets with a perfect IMU).
constexpr double kOutlierNoiseMultiple = 2.5;
// Features weighted below kMisfitMinWeight are left out of the IMU-vs-vision
// misfit check while the others are at least kMisfitMinWeightedShare of all.
constexpr double kMisfitMinWeight = 0.5;
constexpr double kMisfitMinWeightedShare = 0.5;
// Weight of one frame's median in the slow noise estimate (~1 s at 10 Hz).
constexpr double kNoiseEstimateRate = 0.1;

}  // namespace

std::map<int64_t, double> Estimator::solvedFeatureErrorsPx() const {
  std::vector<const double*> poses;
  for (int k = 0; k <= window_.newest(); ++k) poses.push_back(window_.poseBlock(k));
  std::map<int64_t, double> mean_px;
  for (const auto& kv : features_.tracks()) {
    const FeatureTrack& f = kv.second;
    if (features_.usable(f, windowSize()) && f.inv_depth > 0)
      mean_px[kv.first] = meanReprojectionPx(f, poses, extrinsic_, focalLength());
  }
  return mean_px;
}

double Estimator::misfitLimitPx() const {
  return std::max(kOutlierReprojectionPx, kOutlierNoiseMultiple * reprojection_noise_px_);
}

// The median error of the features an accepted solve keeps (moving ones are
// fewer than half) joins the slow estimate.
void Estimator::updateReprojectionNoise(const std::map<int64_t, double>& errors_px) {
  std::vector<double> px;
  for (const auto& kv : errors_px)
    if (kv.second >= 0 && features_.tracks().count(kv.first)) px.push_back(kv.second);
  if (px.empty()) return;
  std::nth_element(px.begin(), px.begin() + px.size() / 2, px.end());
  const double median = px[px.size() / 2];
  reprojection_noise_px_ = reprojection_noise_px_ < 0
                               ? median
                               : (1 - kNoiseEstimateRate) * reprojection_noise_px_ + kNoiseEstimateRate * median;
}

void Estimator::removeReprojectionOutliers(const std::map<int64_t, double>& errors_px) {
  const double limit_px = misfitLimitPx();
  for (const auto& kv : errors_px)
    if (kv.second > limit_px) features_.tracks().erase(kv.first);
}

// A cam1 match that does not fit the solved states is a matching error (in
// every mode: both images see the same instant, so it is not motion): drop
// that match only, the track keeps its cam0 observations.
void Estimator::removeStereoMismatches() {
  auto& tracks = features_.tracks();
  VisualBlocks px_blocks = visualBlocks(false);
  px_blocks.sqrt_info = focalLength();  // residuals in pixels
  for (auto& kv : tracks) {
    FeatureTrack& f = kv.second;
    if (!features_.usable(f, windowSize()) || f.inv_depth <= 0) continue;
    FactorStore store;
    for (const VisualResidual& v : visualResiduals(f, px_blocks, &store)) {
      if (v.right_obs < 0) continue;
      Eigen::VectorXd r(v.cost->num_residuals());
      if (!v.cost->Evaluate(v.blocks.data(), r.data(), nullptr) || !(r.norm() <= kOutlierReprojectionPx))
        f.obs[v.right_obs].has_right = false;
    }
  }
}

bool Estimator::detectFailure(const std::map<int64_t, double>& errors_px, std::string* reason) const {
  const int newest = window_.newest();
  const Eigen::Map<const Eigen::Vector3d> ba = window_.accBias(newest), bg = window_.gyroBias(newest);
  const Eigen::Map<const Eigen::Vector3d> p = window_.position(newest);
  const Eigen::Quaterniond q = window_.rotation(newest);
  char buf[160];
  if (features_.lastTrackedCount() < kMinTrackedFeatures) {
    std::snprintf(buf, sizeof(buf), "too few tracked features (%d < %d)", features_.lastTrackedCount(),
                  kMinTrackedFeatures);
  } else if (!ba.allFinite() || ba.norm() > kMaxAccBias) {
    std::snprintf(buf, sizeof(buf), "accelerometer bias too large (%.2f m/s^2)", ba.norm());
  } else if (!bg.allFinite() || bg.norm() > kMaxGyroBias) {
    std::snprintf(buf, sizeof(buf), "gyroscope bias too large (%.2f rad/s)", bg.norm());
  } else if (!((p - pre_solve_p_).norm() <= kMaxPositionJump)) {
    std::snprintf(buf, sizeof(buf), "position jump of %.2f m in one solve", (p - pre_solve_p_).norm());
  } else if (so3::log(pre_solve_q_.conjugate() * q).norm() > kMaxRotationJump) {
    std::snprintf(buf, sizeof(buf), "rotation jump of %.1f deg in one solve",
                  so3::log(pre_solve_q_.conjugate() * q).norm() * 180.0 / M_PI);
  } else if (solves_since_init_ <= windowSize() || window_.atRest(newest)) {
    // Right after initialization the window still holds the alignment's
    // states and features fit them loosely: no misfit check yet. At a
    // standstill the features that do not fit are movers: the IMU and the
    // static tracks agree that nothing moved.
    return false;
  } else {
    // Slower divergence (an accelerometer glitch the states follow without
    // jumping): the features of the solve no longer fit the solved states.
    // Features the weights hold to be moving do not count while they are a
    // minority: a bus filling a third of the view is not the IMU
    // contradicting vision. When most features lost their weight, the
    // states are what is wrong (an IMU fault), and every feature counts.
    std::vector<double> px, px_weighted;
    for (const auto& kv : errors_px) {
      px.push_back(kv.second);
      const auto w = weights_.find(kv.first);
      if (w == weights_.end() || w->second.weight >= kMisfitMinWeight) px_weighted.push_back(kv.second);
    }
    if (px_weighted.size() >= kMisfitMinWeightedShare * px.size()) px.swap(px_weighted);
    return imuContradictsVision(imuVisionAgreement(px, misfitLimitPx()), reason);
  }
  *reason = buf;
  return true;
}

}  // namespace e2vins
