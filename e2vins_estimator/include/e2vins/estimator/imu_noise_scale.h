// Correction of the stated IMU noise from the data: a
// variance-component estimate (Helmert) from each solved window. If the
// stated covariance is right, the IMU residuals' chi-square at the solution
// equals their redundancy (dims minus what the states absorb); their ratio
// estimates the factor the stated covariance is off by.
#pragma once

#include <vector>

#include <ceres/problem.h>

namespace e2vins {

struct ResidualGroupFit {
  double chi2 = 0.0;        // sum of squared (whitened) residuals of the group
  double redundancy = 0.0;  // dims - tr(N^+ N_group)
  int dims = 0;
};

// Fit of a group of residual blocks in a solved problem: N is the
// Gauss-Newton normal matrix of the whole problem at its current values
// (robust losses applied). `eliminated` are blocks of tangent size 1 that the
// group does not touch and that share no residual with each other (inverse
// depths): they are removed by their Schur complement. Constant blocks are
// left out.
ResidualGroupFit residualGroupFit(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& group,
                                  const std::vector<double*>& eliminated);

// Smoothed multiplicative correction of the IMU covariance.
class ImuNoiseScale {
 public:
  // Fits with less redundancy are ignored. An IMU trusted 400x too much
  // leaves it below 1 of 150 dims, and its chi-square is still the signal.
  static constexpr double kMinRedundancy = 0.25;
  // A window's estimate moves the scale by at most this factor ...
  static constexpr double kMaxStepFactor = 4.0;
  // ... and by this share of its logarithm (about 3 s at 10 Hz to settle).
  static constexpr double kGain = 0.3;
  // The correction stays within these (variance) bounds: x0.01..x100 in sigma.
  static constexpr double kMinScale = 1e-4, kMaxScale = 1e4;

  double variance() const;
  double sigma() const;
  // Moves the scale by gain x the fit's log-ratio (clamped); returns the
  // factor the variance moved by (1 when the fit was ignored).
  double update(const ResidualGroupFit& fit, double gain = kGain);

 private:
  double log_variance_ = 0.0;
};

}  // namespace e2vins
