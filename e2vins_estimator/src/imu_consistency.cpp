#include "e2vins/estimator/imu_consistency.h"

#include <cstdio>

#include <Eigen/Core>

#include "e2vins/estimator/reprojection_factor.h"

namespace e2vins {

namespace {

// Share of misfit features above which vision contradicts the states.
// Measured (simulator, 10 Hz solves): clean level-none 60 s runs at most
// 0.02; level-high runs at most 0.15 (a car close to a 752x480 camera, mode
// residual); a 40 m/s^2 accelerometer glitch 0.28 after 0.5 s, rising to
// 0.5; a 5 rad/s gyroscope glitch 0.27 on its second frame.
constexpr double kMaxMisfitShare = 0.25;
// Below this many features the share says too little.
constexpr int kMinFeatures = 20;

}  // namespace

double meanReprojectionPx(const FeatureTrack& track, const std::vector<const double*>& slot_poses,
                          const double* extrinsic, double focal) {
  double sum = 0.0;
  int n = 0;
  for (size_t k = 1; k < track.obs.size(); ++k) {
    const size_t j = static_cast<size_t>(track.start_frame) + k;
    if (track.start_frame < 0 || j >= slot_poses.size()) break;
    // sqrt_info = focal: residuals come out in pixels.
    const ReprojectionFactor factor(track.obs[0].pt, track.obs[k].pt, focal);
    const double* params[] = {slot_poses[track.start_frame], slot_poses[j], extrinsic, &track.inv_depth};
    Eigen::Vector2d r;
    if (!factor.Evaluate(params, r.data(), nullptr) || !r.allFinite()) continue;
    sum += r.norm();
    ++n;
  }
  return n > 0 ? sum / n : -1.0;
}

ImuVisionAgreement imuVisionAgreement(const std::vector<double>& mean_px, double misfit_px) {
  ImuVisionAgreement a;
  a.misfit_px = misfit_px;
  int misfit = 0;
  for (const double px : mean_px) {
    if (!(px >= 0)) continue;
    ++a.features;
    misfit += px > misfit_px;
  }
  if (a.features > 0) a.misfit_share = static_cast<double>(misfit) / a.features;
  return a;
}

bool imuContradictsVision(const ImuVisionAgreement& a, std::string* reason) {
  if (a.features < kMinFeatures || a.misfit_share <= kMaxMisfitShare) return false;
  char buf[160];
  std::snprintf(buf, sizeof(buf),
                "IMU contradicts vision (%.0f %% of the features off by > %.0f px, limit %.0f %%)",
                100.0 * a.misfit_share, a.misfit_px, 100.0 * kMaxMisfitShare);
  *reason = buf;
  return true;
}

}  // namespace e2vins
