// The pipeline's latest state at IMU rate (what the estimator node publishes
// as imu_propagate): one state per IMU sample once initialized, each the
// newest solved frame carried on by the IMU, and frames solved exactly as
// without it.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "e2vins/system/pipeline.h"
#include "../estimator/synthetic_sequence.h"

namespace e2vins {
namespace {

struct Recorded {
  std::vector<ImuSample> imu;
  std::vector<FeatureFrame> frames;  // frames[i] follows imu[frame_after[i]]
  std::vector<size_t> frame_after;
};

Recorded record(e2vins_test::SyntheticSequence& seq, double duration) {
  Recorded r;
  for (int k = 0; k * seq.imuDt() <= duration; ++k) {
    r.imu.push_back(seq.imu(k));
    if (!seq.isFrame(k)) continue;
    r.frames.push_back(seq.frame(k * seq.imuDt()));
    r.frame_after.push_back(r.imu.size() - 1);
  }
  return r;
}

struct ImuRateState {
  TimedPose pose;
  Eigen::Vector3d velocity;
};

struct Replay {
  std::vector<FrameReport> reports;
  std::vector<ImuRateState> states;  // in arrival order
  std::vector<size_t> states_before_frame;  // states.size() when each frame was handed over
};

Replay replay(const Config& config, const Recorded& data, bool imu_rate_state) {
  PipelineOptions options;
  options.run_front_ends = false;
  options.deterministic = true;
  options.imu_rate_state = imu_rate_state;
  Pipeline pipeline(config, nullptr, options);
  Replay out;
  size_t next_frame = 0;
  for (size_t k = 0; k < data.imu.size(); ++k) {
    pipeline.addImu(data.imu[k]);
    // The back end runs inline here (no overlap): the sample's state is ready.
    ImuRateState s;
    if (pipeline.takeImuRateState(&s.pose, &s.velocity)) out.states.push_back(s);
    EXPECT_FALSE(pipeline.takeImuRateState(&s.pose, &s.velocity)) << "a state was handed out twice";
    while (next_frame < data.frames.size() && data.frame_after[next_frame] == k) {
      out.states_before_frame.push_back(out.states.size());
      out.reports.push_back(pipeline.processFeatures(data.frames[next_frame++], nullptr));
    }
  }
  return out;
}

class ImuRateStateTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    e2vins_test::SequenceSpec spec;
    spec.num_landmarks = 400;
    e2vins_test::SyntheticSequence seq(spec);
    config_ = new Config(seq.config());
    data_ = new Recorded(record(seq, 5.0));
    with_ = new Replay(replay(*config_, *data_, true));
    without_ = new Replay(replay(*config_, *data_, false));
  }
  static void TearDownTestSuite() {
    delete config_;
    delete data_;
    delete with_;
    delete without_;
  }
  static Config* config_;
  static Recorded* data_;
  static Replay *with_, *without_;
};
Config* ImuRateStateTest::config_ = nullptr;
Recorded* ImuRateStateTest::data_ = nullptr;
Replay* ImuRateStateTest::with_ = nullptr;
Replay* ImuRateStateTest::without_ = nullptr;

TEST_F(ImuRateStateTest, FramesAreSolvedExactlyAsWithout) {
  ASSERT_EQ(with_->reports.size(), without_->reports.size());
  int solved = 0;
  for (size_t i = 0; i < with_->reports.size(); ++i) {
    const FrameReport &a = with_->reports[i], &b = without_->reports[i];
    ASSERT_EQ(a.pose_valid, b.pose_valid) << "frame " << i;
    if (!a.pose_valid) continue;
    ++solved;
    EXPECT_EQ(a.pose.p, b.pose.p) << "frame " << i;
    EXPECT_EQ(a.pose.q.coeffs(), b.pose.q.coeffs()) << "frame " << i;
  }
  EXPECT_GT(solved, 20);
  EXPECT_TRUE(without_->states.empty());
}

TEST_F(ImuRateStateTest, OneStatePerSampleOnceInitialized) {
  size_t first_solved = 0;
  while (first_solved < with_->reports.size() && !with_->reports[first_solved].pose_valid) ++first_solved;
  ASSERT_LT(first_solved, with_->reports.size());
  // Nothing up to the first solved frame; then every later sample gives one.
  EXPECT_EQ(with_->states_before_frame[first_solved], 0u);
  const size_t samples_after = data_->imu.size() - 1 - data_->frame_after[first_solved];
  EXPECT_EQ(with_->states.size(), samples_after);
  for (size_t i = 1; i < with_->states.size(); ++i)
    EXPECT_NEAR(with_->states[i].pose.t - with_->states[i - 1].pose.t, 1.0 / 200.0, 1e-9) << "state " << i;
}

// The state handed out just before a frame is the previous frame's solve
// carried over 0.1 s by the IMU: it must land where the new solve puts the
// frame, and its velocity too.
// (The first solves after initialization still move the window by a few
// cm: the bound on the largest gap is looser than on the typical one.)
TEST_F(ImuRateStateTest, PropagatedStateMeetsTheNextSolvedFrame) {
  std::vector<double> gaps_m;
  for (size_t i = 1; i < with_->reports.size(); ++i) {
    const FrameReport& frame = with_->reports[i];
    if (!frame.pose_valid || !with_->reports[i - 1].pose_valid) continue;
    const size_t n = with_->states_before_frame[i];
    ASSERT_GT(n, 0u);
    const ImuRateState& before = with_->states[n - 1];
    EXPECT_NEAR(before.pose.t, frame.t, 1e-9);
    gaps_m.push_back((before.pose.p - frame.pose.p).norm());
    EXPECT_LT(gaps_m.back(), 0.05) << "frame " << i;
    EXPECT_LT((before.velocity - frame.velocity).norm(), 0.2) << "frame " << i;
    EXPECT_LT(before.pose.q.angularDistance(frame.pose.q), 0.01) << "frame " << i;
  }
  ASSERT_GT(gaps_m.size(), 20u);
  std::nth_element(gaps_m.begin(), gaps_m.begin() + gaps_m.size() / 2, gaps_m.end());
  EXPECT_LT(gaps_m[gaps_m.size() / 2], 0.01);
}

}  // namespace
}  // namespace e2vins
