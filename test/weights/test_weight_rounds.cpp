// The alternating weight update inside the estimator: a synthetic
// window with one object moving on its own, static landmarks around, event
// evidence high on the object; the weights must separate the two. Also the
// estimator-level versions of "no evidence keeps w = 1" and the guard.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "../estimator/synthetic_sequence.h"
#include "e2vins/estimator/dynamicity_weights.h"
#include "e2vins/estimator/estimator.h"

using namespace e2vins;
using e2vins_test::SequenceSpec;
using e2vins_test::SyntheticSequence;

namespace {

constexpr int64_t kObjectIdBase = 100000;
constexpr int kObjectPoints = 20;

// Points of a box about 5 m ahead that follows the camera and sways 0.4 m
// sideways and up and down: no static point explains its image motion.
std::vector<FeatureObservation> objectFeatures(double t) {
  std::vector<FeatureObservation> out;
  const Eigen::Vector3d sway(0.4 * std::sin(2.0 * t), 0.25 * std::sin(3.0 * t + 1.0), 0.0);
  for (int k = 0; k < kObjectPoints; ++k) {
    const Eigen::Vector3d P_c = Eigen::Vector3d(-0.6 + 0.3 * (k % 5), -0.5 + 0.15 * (k / 5), 5.0 + 0.1 * (k % 3)) + sway;
    FeatureObservation o;
    o.id = kObjectIdBase + k;
    o.x = P_c.x() / P_c.z();
    o.y = P_c.y() / P_c.z();
    o.u = 376 * o.x + 376;
    o.v = 376 * o.y + 240;
    o.dynamicity = 0.9;
    out.push_back(o);
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

EstimatorOptions deterministic() {
  EstimatorOptions o;
  o.deterministic = true;
  return o;
}

struct RunResult {
  int solved_frames = 0;
  std::vector<double> object_weights, static_weights;  // features optimized at least 3 times, at the end
};

// Feeds `duration` seconds; with_object adds the swaying object (d = 0.9) and
// gives the static features d = 0.1.
RunResult run(SyntheticSequence& seq, Estimator& est, double duration, bool with_object) {
  RunResult out;
  for (int k = 0; k * seq.imuDt() <= duration; ++k) {
    est.addImu(seq.imu(k));
    if (!seq.isFrame(k)) continue;
    const double t = k * seq.imuDt();
    FeatureFrame frame = seq.frame(t);
    if (with_object) {
      for (auto& o : frame.features) o.dynamicity = 0.1;
      for (const auto& o : objectFeatures(t)) frame.features.push_back(o);
    }
    if (est.processFrame(frame).pose_valid) ++out.solved_frames;
  }
  for (const auto& kv : est.featureWeights()) {
    if (kv.second.times_optimized < 3) continue;
    (kv.first >= kObjectIdBase ? out.object_weights : out.static_weights).push_back(kv.second.weight);
  }
  return out;
}

void installWeightUpdate(Estimator* est, const Config& config, bool has_events) {
  est->setWeightUpdate(WeightRoundFn([config, has_events](const WeightRound& round,
                                                          std::map<int64_t, FeatureWeightState>* weights) {
    return solveAgain(round, applyWeightRound(round, config, has_events, weights), config);
  }));
}

}  // namespace

TEST(WeightRounds, MovingObjectIsDownWeightedStaticKept) {
  SequenceSpec spec;  // 800 landmarks: the object is a minority of the window
  SyntheticSequence seq(spec);
  Config& config = seq.config();
  config.dynamicity_mode = DynamicityMode::kEvents;
  config.lambda_static = Config().lambda_static;
  config.lambda_event = Config().lambda_event;
  config.lambda_momentum = Config().lambda_momentum;
  Estimator est(config, deterministic());
  installWeightUpdate(&est, config, true);
  const RunResult r = run(seq, est, 5.0, true);
  ASSERT_GT(r.solved_frames, 10) << "the estimator did not initialize with the object in view";
  ASSERT_GE(r.object_weights.size(), 5u);
  ASSERT_GE(r.static_weights.size(), 20u);
  const double w_object = median(r.object_weights), w_static = median(r.static_weights);
  std::printf("median weight: object %.3f (%zu), static %.3f (%zu)\n", w_object, r.object_weights.size(),
              w_static, r.static_weights.size());
  EXPECT_LT(w_object, 0.3);
  EXPECT_GT(w_static, 0.8);
}

TEST(WeightRounds, NoEvidenceKeepsEveryWeightAtOne) {
  SequenceSpec spec;
  spec.num_landmarks = 400;
  spec.pixel_sigma_px = 0.0;
  spec.imu_noise = false;
  SyntheticSequence seq(spec);
  Config& config = seq.config();
  config.dynamicity_mode = DynamicityMode::kResidual;  // λe = 0
  config.lambda_momentum = 0.0;
  Estimator est(config, deterministic());
  installWeightUpdate(&est, config, false);
  const RunResult r = run(seq, est, 3.0, false);
  ASSERT_GT(r.solved_frames, 5);
  ASSERT_FALSE(r.static_weights.empty());
  for (const auto& kv : est.featureWeights()) EXPECT_NEAR(kv.second.weight, 1.0, 1e-3) << "feature " << kv.first;
}

TEST(WeightRounds, GuardKeepsEnoughFeaturesWhenEveryResidualIsLarge) {
  SequenceSpec spec;
  spec.num_landmarks = 400;
  SyntheticSequence seq(spec);
  Config& config = seq.config();
  config.dynamicity_mode = DynamicityMode::kResidual;
  config.lambda_static = 0.5;
  config.min_effective_features = 20;
  Estimator est(config, deterministic());
  int rounds = 0, guarded = 0;
  bool sum_ok = true;
  est.setWeightUpdate(WeightRoundFn([&](const WeightRound& round, std::map<int64_t, FeatureWeightState>* weights) {
    WeightRound inflated = round;
    for (auto& kv : inflated.residual_costs) kv.second = 1e4 * (kv.second + 1.0);  // every feature looks moving
    const WeightRoundOutcome outcome = applyWeightRound(inflated, config, false, weights);
    double sum = 0.0;
    int solved = 0;
    for (const auto& kv : inflated.residual_costs)
      if (!inflated.outside_solve.count(kv.first)) {
        sum += weights->at(kv.first).weight;
        ++solved;
      }
    sum_ok &= sum >= std::min(20.0, 0.9 * solved) - 1e-6;
    ++rounds;
    guarded += outcome.guard_fired;
    return solveAgain(round, outcome, config);
  }));
  const RunResult r = run(seq, est, 3.0, false);
  ASSERT_GT(r.solved_frames, 5);
  EXPECT_GT(rounds, 0);
  EXPECT_EQ(guarded, rounds);  // with such residuals it has to fire every time
  EXPECT_TRUE(sum_ok);
}
