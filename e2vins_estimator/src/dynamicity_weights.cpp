#include "e2vins/estimator/dynamicity_weights.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace e2vins {

WeightPriors weightPriorsFor(const Config& config) {
  WeightPriors priors;
  priors.lambda_static = config.lambda_static;
  priors.lambda_momentum = config.lambda_momentum;
  priors.lambda_event = config.dynamicity_mode == DynamicityMode::kEvents ? config.lambda_event : 0.0;
  return priors;
}

namespace {
double eventLambda(const FeatureWeightInput& input, const WeightPriors& priors) {
  return input.has_event_evidence ? priors.lambda_event : 0.0;
}
}  // namespace

double closedFormWeight(const FeatureWeightInput& input, const WeightPriors& priors) {
  const double lambda_e = eventLambda(input, priors);
  const double lambda_m = priors.lambda_momentum * input.times_optimized;
  const double numerator =
      priors.lambda_static + lambda_e * (1.0 - input.dynamicity) + lambda_m * input.previous_weight;
  const double denominator = input.residual_cost + priors.lambda_static + lambda_e + lambda_m;
  if (denominator <= 0.0) return 1.0;  // no term at all: nothing argues against the feature
  // The objective is a convex quadratic in w, so clamping its minimizer gives
  // the minimizer over [0, 1].
  return std::clamp(numerator / denominator, 0.0, 1.0);
}

double featureWeightObjective(double w, const FeatureWeightInput& input, const WeightPriors& priors) {
  const double lambda_e = eventLambda(input, priors);
  const double lambda_m = priors.lambda_momentum * input.times_optimized;
  const double target_e = 1.0 - input.dynamicity;
  return w * w * input.residual_cost + priors.lambda_static * (1 - w) * (1 - w) +
         lambda_e * (w - target_e) * (w - target_e) +
         lambda_m * (w - input.previous_weight) * (w - input.previous_weight);
}

WeightUpdate updateWeights(const std::vector<FeatureWeightInput>& inputs, const WeightPriors& priors,
                           int min_effective_features) {
  WeightUpdate update;
  auto solve = [&](double lambda_static) {
    WeightPriors p = priors;
    p.lambda_static = lambda_static;
    update.weights.resize(inputs.size());
    for (size_t i = 0; i < inputs.size(); ++i) update.weights[i] = closedFormWeight(inputs[i], p);
    return std::accumulate(update.weights.begin(), update.weights.end(), 0.0);
  };
  const double target = std::min<double>(min_effective_features, 0.9 * inputs.size());
  update.lambda_static_used = priors.lambda_static;
  update.effective_features = solve(priors.lambda_static);
  if (update.effective_features >= target || inputs.empty()) return update;

  // Σw grows monotonically with λs towards the number of features: bracket
  // the smallest λs that reaches the target, then bisect.
  update.guard_fired = true;
  double low = priors.lambda_static, high = std::max(1.0, 2.0 * priors.lambda_static);
  while (solve(high) < target && high < 1e12) {
    low = high;
    high *= 4.0;
  }
  for (int i = 0; i < 50; ++i) {
    const double mid = 0.5 * (low + high);
    (solve(mid) >= target ? high : low) = mid;
  }
  update.lambda_static_used = high;
  update.effective_features = solve(high);
  return update;
}

namespace {
// Weight change below which re-solving the states would gain nothing.
constexpr double kWeightChangeToResolve = 0.02;
}  // namespace

WeightRoundOutcome applyWeightRound(const WeightRound& round, const Config& config, bool frame_has_events,
                                    std::map<int64_t, FeatureWeightState>* weights) {
  auto inputOf = [&](const FeatureWeightState& state, double residual_cost) {
    FeatureWeightInput input;
    input.residual_cost = residual_cost;
    input.dynamicity = state.dynamicity;
    input.has_event_evidence = frame_has_events;
    input.previous_weight = state.weight;
    input.times_optimized = state.times_optimized;
    return input;
  };
  std::vector<int64_t> solved_ids, young_ids;
  std::vector<FeatureWeightInput> solved, young;
  for (const auto& kv : round.residual_costs) {
    const auto terms = round.residual_terms.find(kv.first);
    const int n_terms = terms == round.residual_terms.end() ? 1 : std::max(1, terms->second);
    // Per observation: the priors then mean the same for a feature seen in 3
    // frames as in 11, instead of long (static) tracks sinking just for
    // having accumulated pixel noise.
    const FeatureWeightInput input = inputOf((*weights)[kv.first], kv.second / n_terms);
    const bool in_solve = !round.outside_solve.count(kv.first);
    (in_solve ? solved_ids : young_ids).push_back(kv.first);
    (in_solve ? solved : young).push_back(input);
  }
  const WeightPriors priors = weightPriorsFor(config);
  // The guard counts the features that constrain the states.
  const WeightUpdate update = updateWeights(solved, priors, config.min_effective_features);
  WeightRoundOutcome outcome;
  outcome.guard_fired = update.guard_fired;
  outcome.lambda_static_used = update.lambda_static_used;
  for (size_t i = 0; i < solved_ids.size(); ++i) {
    double& weight = (*weights)[solved_ids[i]].weight;
    outcome.largest_change = std::max(outcome.largest_change, std::abs(update.weights[i] - weight));
    weight = update.weights[i];
  }
  WeightPriors young_priors = priors;
  young_priors.lambda_static = update.lambda_static_used;
  for (size_t i = 0; i < young_ids.size(); ++i)
    (*weights)[young_ids[i]].weight = closedFormWeight(young[i], young_priors);
  // Features seen once have only their event evidence so far.
  for (auto& kv : *weights)
    if (!round.residual_costs.count(kv.first) && kv.second.times_optimized == 0)
      kv.second.weight = closedFormWeight(inputOf(kv.second, 0.0), young_priors);
  return outcome;
}

bool solveAgain(const WeightRound& round, const WeightRoundOutcome& outcome, const Config& config) {
  const bool still_gaining =
      round.initial_cost > 0 && round.final_cost / round.initial_cost < config.alternating_converge;
  return outcome.largest_change > kWeightChangeToResolve && still_gaining;
}

}  // namespace e2vins
