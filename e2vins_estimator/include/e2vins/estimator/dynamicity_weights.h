// Step (b) of the alternating optimization: with the states
// fixed, each feature's weight minimizes
//   w^2 S + λs (1 - w)^2 + λe (w - (1 - d))^2 + λm n (w - w_prev)^2,  w in [0, 1]
// in closed form, and a guard keeps the weights from collapsing.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "e2vins/common/config.h"
#include "e2vins/estimator/estimator.h"

namespace e2vins {

struct WeightPriors {
  double lambda_static = 0.5;
  double lambda_event = 4.0;
  double lambda_momentum = 0.2;
};

// Priors of a mode: off -> no reweighting (callers keep w = 1), residual ->
// λe = 0, events -> as configured.
WeightPriors weightPriorsFor(const Config& config);

struct FeatureWeightInput {
  double residual_cost = 0.0;   // S_i = Σ_j ρ(‖r_ij‖²), with the states fixed
  double dynamicity = 0.0;      // d̄_i, smoothed event evidence in [0, 1]
  bool has_event_evidence = false;  // false: λe = 0 for this feature
  double previous_weight = 1.0; // w̄_i
  int times_optimized = 0;      // n_i
};

// The minimizer of the per-feature objective above, clamped to [0, 1].
double closedFormWeight(const FeatureWeightInput& input, const WeightPriors& priors);

// The objective itself (for tests and diagnostics).
double featureWeightObjective(double w, const FeatureWeightInput& input, const WeightPriors& priors);

struct WeightUpdate {
  std::vector<double> weights;
  double lambda_static_used = 0.0;  // raised above the configured one when the guard fired
  bool guard_fired = false;
  double effective_features = 0.0;  // Σ w
};

// Updates every weight; if Σ w falls below min_effective_features (or, with
// fewer features than that, below 90 % of their number) raises λs for this
// window until it does not.
WeightUpdate updateWeights(const std::vector<FeatureWeightInput>& inputs, const WeightPriors& priors,
                           int min_effective_features);

// One step (b) after a solve of the estimator (its WeightRound): S_i taken
// per observation (mean robust cost), the guard over the features in the
// solve, young features (scored, not yet solved) and features seen once
// (event evidence only) given their weights too, so that they enter their
// first solve with them.
struct WeightRoundOutcome {
  double largest_change = 0.0;  // over the features in the solve
  bool guard_fired = false;
  double lambda_static_used = 0.0;
};
WeightRoundOutcome applyWeightRound(const WeightRound& round, const Config& config, bool frame_has_events,
                                    std::map<int64_t, FeatureWeightState>* weights);

// The stopping rule of the alternation: solve again only if
// the weights of solved features moved and the round still gained more than
// 1 - alternating_converge of its cost.
bool solveAgain(const WeightRound& round, const WeightRoundOutcome& outcome, const Config& config);

}  // namespace e2vins
