// The closed-form weight update against a numerical minimization of the same
// per-feature objective, and the weight-collapse guard.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "e2vins/estimator/dynamicity_weights.h"

namespace e2vins {
namespace {

// Bisection on the sign of the central-difference derivative over [0, 1]:
// independent of the closed form, and exact to rounding for a quadratic.
double numericalMinimizer(const FeatureWeightInput& input, const WeightPriors& priors) {
  const double h = 1e-4;
  auto slope = [&](double w) {
    return featureWeightObjective(w + h, input, priors) - featureWeightObjective(w - h, input, priors);
  };
  if (slope(0.0) >= 0) return 0.0;
  if (slope(1.0) <= 0) return 1.0;
  double low = 0.0, high = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (low + high);
    (slope(mid) > 0 ? high : low) = mid;
  }
  return 0.5 * (low + high);
}

TEST(DynamicityWeights, ClosedFormEqualsNumericalMinimumOverRandomInputs) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    FeatureWeightInput input;
    input.residual_cost = std::pow(10.0, 4 * unit(rng) - 2);  // 0.01 .. 100
    input.dynamicity = unit(rng);
    input.has_event_evidence = unit(rng) < 0.8;
    input.previous_weight = unit(rng);
    input.times_optimized = static_cast<int>(unit(rng) * 20);
    WeightPriors priors{5 * unit(rng), 5 * unit(rng), unit(rng)};
    const double closed = closedFormWeight(input, priors);
    const double numeric = numericalMinimizer(input, priors);
    ASSERT_NEAR(closed, numeric, 1e-9) << "trial " << trial;
  }
}

TEST(DynamicityWeights, ZeroResidualsAndNoOtherPriorsKeepEveryWeightAtOne) {
  const WeightPriors priors{2.0, 0.0, 0.0};
  std::vector<FeatureWeightInput> inputs(50);
  for (auto& input : inputs) input.previous_weight = 0.3;  // ignored: λm = 0
  const WeightUpdate update = updateWeights(inputs, priors, 20);
  for (double w : update.weights) EXPECT_DOUBLE_EQ(w, 1.0);
  EXPECT_FALSE(update.guard_fired);
}

TEST(DynamicityWeights, EventEvidencePullsWeightsDownOnlyWhenPresent) {
  const WeightPriors priors{2.0, 1.0, 0.2};
  FeatureWeightInput dynamic;
  dynamic.residual_cost = 1.0;
  dynamic.dynamicity = 0.95;
  dynamic.has_event_evidence = true;
  FeatureWeightInput no_evidence = dynamic;
  no_evidence.has_event_evidence = false;
  EXPECT_LT(closedFormWeight(dynamic, priors), closedFormWeight(no_evidence, priors));
}

TEST(DynamicityWeights, GuardKeepsEffectiveFeaturesWhenEveryResidualIsLarge) {
  const WeightPriors priors{2.0, 1.0, 0.2};
  std::vector<FeatureWeightInput> inputs(60);
  for (auto& input : inputs) {
    input.residual_cost = 1e4;
    input.dynamicity = 0.9;
    input.has_event_evidence = true;
  }
  const WeightUpdate update = updateWeights(inputs, priors, 20);
  EXPECT_TRUE(update.guard_fired);
  EXPECT_GT(update.lambda_static_used, priors.lambda_static);
  double sum = 0;
  for (double w : update.weights) sum += w;
  EXPECT_GE(sum, 20.0 - 1e-9);
  EXPECT_NEAR(sum, update.effective_features, 1e-9);
  EXPECT_LT(sum, 20.5);  // raised just enough, not to all-ones
}

TEST(DynamicityWeights, ModesSetTheEventPrior) {
  Config config;
  config.lambda_event = 3.0;
  config.dynamicity_mode = DynamicityMode::kResidual;
  EXPECT_EQ(weightPriorsFor(config).lambda_event, 0.0);
  config.dynamicity_mode = DynamicityMode::kEvents;
  EXPECT_EQ(weightPriorsFor(config).lambda_event, 3.0);
}

}  // namespace
}  // namespace e2vins
