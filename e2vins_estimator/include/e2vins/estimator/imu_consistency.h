// IMU-vs-vision consistency for failure detection. An IMU
// fault (an accelerometer or gyroscope glitch) does not show in the IMU
// factors after a solve: their information is so much larger than that of
// the robustly weighted reprojections that the solver follows the IMU and
// vision gives way. It shows in the reprojections instead: at the solved
// states, a large share of the static features no longer lands where it was
// seen. On clean data almost none does, and moving objects rarely cover
// enough of the image to come close.
#pragma once

#include <string>
#include <vector>

#include "e2vins/estimator/feature_manager.h"

namespace e2vins {

// Mean reprojection error in pixels of a track's observations against its
// first (anchor) one, at the window's pose blocks (p, q xyzw, by slot) and
// extrinsic block; focal in pixels. Negative when nothing could be evaluated.
double meanReprojectionPx(const FeatureTrack& track, const std::vector<const double*>& slot_poses,
                          const double* extrinsic, double focal);

struct ImuVisionAgreement {
  int features = 0;           // features with a reprojection error
  double misfit_px = 0.0;     // the misfit limit used
  double misfit_share = 0.0;  // share of them off by more than misfit_px
};

// From the features' mean reprojection errors (negative ones are skipped)
// and the misfit limit in pixels (the estimator's outlier limit).
// Unweighted on purpose: residual-based dynamicity weights take the features
// an IMU fault throws off for moving ones, which would hide the fault.
ImuVisionAgreement imuVisionAgreement(const std::vector<double>& mean_px, double misfit_px);

// True, with a one-line reason, when the solved states contradict vision
// far beyond what outliers explain.
bool imuContradictsVision(const ImuVisionAgreement& agreement, std::string* reason);

}  // namespace e2vins
