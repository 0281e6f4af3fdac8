// The residual blocks of the estimator's window problem, as one list that
// the solve adds to its Ceres problem and the marginalization linearizes
// (estimator_residuals.cpp builds it).
#pragma once

#include <memory>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include "e2vins/estimator/feature_manager.h"

namespace e2vins {

// Where the visual residuals of a track find their parameter blocks.
struct VisualBlocks {
  std::vector<double*> poses;     // window slots
  double* extrinsic0 = nullptr;
  double* extrinsic1 = nullptr;   // null: mono
  double* td = nullptr;           // null: td not estimated
  double sqrt_info = 1.0;
};

// Keeps the cost functions and losses of one problem (or one
// marginalization) alive; Ceres does not own them.
struct FactorStore {
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  ceres::CostFunction* keep(ceres::CostFunction* c) {
    costs.emplace_back(c);
    return c;
  }
  ceres::LossFunction* keep(ceres::LossFunction* l) {
    losses.emplace_back(l);
    return l;
  }
};

struct VisualResidual {
  ceres::CostFunction* cost;
  std::vector<double*> blocks;
  int right_obs = -1;  // stereo terms: the observation whose cam1 point this is
};

// The reprojection residuals of one track: cam0 of every later frame against
// the anchor, and in stereo cam1 of every frame the matcher found it in.
std::vector<VisualResidual> visualResiduals(FeatureTrack& track, const VisualBlocks& blocks, FactorStore* store);

// Which residuals of the window to list.
enum class ResidualScope {
  kWindow,       // everything the solve of the window uses
  kOldestFrame,  // what marginalizing the oldest frame folds into the prior
};

struct WindowResidual {
  enum class Kind { kMarginalizationPrior, kBiasPrior, kImu, kZeroVelocity, kVisual };
  Kind kind;
  ceres::CostFunction* cost;
  ceres::LossFunction* loss;  // null: squared
  std::vector<double*> blocks;
  double* inverse_depth;      // visual residuals: the track's depth block
};

struct WindowResiduals {
  std::vector<WindowResidual> residuals;  // in the order they enter the problem
  std::vector<double*> inverse_depths;    // of the tracks with visual residuals, in order
};

}  // namespace e2vins
