// The check of the frames-to-events converter: on a short simulated VIODE-layout
// sequence, events converted from the 20 Hz frames against the simulator's
// own events (rendered at 500 Hz): rate within a factor of 1.5, fraction of
// ON events within 10 % (relative); and the dynamicity map built from each
// stream, scored by ROC AUC against the true motion masks, within 0.05.
// The converter models the same sensor as the simulator (its threshold,
// noise and refractory settings, another seed), as a config with the
// sensor's synth_* keys would have it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <string>
#include <memory>

#include "e2vins/event_frontend/event_frontend.h"
#include "e2vins/event_frontend/frames_to_events.h"
#include "e2vins/sim/options.h"
#include "e2vins/sim/sequence.h"

namespace e2vins {
namespace {

struct Counts {
  size_t events = 0, on = 0;
  double onFraction() const { return events ? static_cast<double>(on) / events : 0.0; }
};

// ROC AUC of a [0,1] score image against a mask, pooled over frames through
// histograms (ties count one half).
class PooledAuc {
 public:
  void add(const cv::Mat& score, const cv::Mat& mask) {
    for (int y = 0; y < score.rows; ++y) {
      const float* d = score.ptr<float>(y);
      const uchar* m = mask.ptr<uchar>(y);
      for (int x = 0; x < score.cols; ++x) {
        const int bin = std::clamp(static_cast<int>(d[x] * (kBins - 1) + 0.5f), 0, kBins - 1);
        (m[x] ? positive_ : negative_)[bin] += 1.0;
      }
    }
  }
  double auc() const {
    double below = 0.0, sum = 0.0, pos = 0.0, neg = 0.0;
    for (int b = 0; b < kBins; ++b) {
      sum += positive_[b] * (below + 0.5 * negative_[b]);
      below += negative_[b];
      pos += positive_[b];
      neg += negative_[b];
    }
    return pos > 0 && neg > 0 ? sum / (pos * neg) : 0.5;
  }

 private:
  static constexpr int kBins = 1024;
  std::array<double, kBins> positive_{}, negative_{};
};

// The simulator's event model with another seed.
EventSynthesisConfig converterModel(const sim::SimOptions& options) {
  EventSynthesisConfig c = options.events_config;
  c.seed = options.events_config.seed + 1;
  return c;
}

// Keeps the frames for later conversions, counts the simulator's events and
// runs one event front end on the simulator's events and one on events
// converted on the fly from the frames, scoring both maps per frame.
class SequenceJudge : public sim::SequenceSink {
 public:
  explicit SequenceJudge(const sim::SequenceGenerator& g) : sensor_(converterModel(g.options())) {
    const Eigen::Matrix4d body_T_cam = g.layout().body_T_cam.matrix();
    for (auto& f : frontends_) f = std::make_unique<EventFrontend>(g.camera(), body_T_cam, 0.03, 0.7);
  }
  void onImu(const ImuSample& sample, const sim::BodyState&, const Eigen::Vector3d&,
             const Eigen::Vector3d& gyr_bias) override {
    for (auto& f : frontends_) {
      f->addImu(sample);
      f->setGyroBias(gyr_bias);
    }
  }
  void onFrame(double t, const cv::Mat& image, const cv::Mat& mask, const sim::RenderOutput&) override {
    times.push_back(t);
    frames.push_back(image.clone());
    if (!converter_) converter_ = std::make_unique<FramesToEvents>(image.cols, image.rows, sensor_);
    std::vector<Event> converted;
    std::string error;
    EXPECT_TRUE(converter_->addFrame(image, t, &converted, &error)) << error;
    frontends_[1]->addEvents(converted);
    const EventFrontendResult truth_map = frontends_[0]->process(t);
    const EventFrontendResult converted_map = frontends_[1]->process(t);
    // Judge only frames that show motion and where both maps exist.
    if (truth_map.enough_events && converted_map.enough_events && cv::countNonZero(mask) > 0) {
      auc_truth.add(truth_map.dynamicity, mask);
      auc_converted.add(converted_map.dynamicity, mask);
      ++judged_frames;
    }
  }
  void onEvents(double, const std::vector<Event>& events) override {
    frontends_[0]->addEvents(events);
    for (const Event& e : events) {
      ++truth.events;
      truth.on += e.polarity ? 1 : 0;
    }
  }
  std::vector<double> times;
  std::vector<cv::Mat> frames;
  Counts truth;
  PooledAuc auc_truth, auc_converted;
  int judged_frames = 0;

 private:
  EventSynthesisConfig sensor_;
  std::unique_ptr<FramesToEvents> converter_;
  std::array<std::unique_ptr<EventFrontend>, 2> frontends_;  // simulator's events, converted events
};

Counts convert(const SequenceJudge& sequence, const EventSynthesisConfig& config) {
  const cv::Mat& first = sequence.frames.front();
  FramesToEvents converter(first.cols, first.rows, config);
  Counts counts;
  std::vector<Event> events;
  std::string error;
  for (size_t k = 0; k < sequence.frames.size(); ++k) {
    events.clear();
    EXPECT_TRUE(converter.addFrame(sequence.frames[k], sequence.times[k], &events, &error)) << error;
    for (const Event& e : events) {
      ++counts.events;
      counts.on += e.polarity ? 1 : 0;
    }
  }
  return counts;
}

// One simulated sequence shared by the tests below (it takes most of the time).
class FramesToEventsSim : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // As e2vins_sim makes it, so with the VIODE layout's own event model.
    const char* argv[] = {"sim", "--layout", "viode", "--level", "high", "--seed", "1", "--duration", "2",
                          "--out", "/nonexistent", "--threads", "1"};
    bool help = false;
    std::string error;
    ASSERT_TRUE(sim::parseSimOptions(static_cast<int>(std::size(argv)), argv, &options_, &help, &error)) << error;
    sim::SequenceGenerator generator(options_);
    sequence_ = new SequenceJudge(generator);
    generator.run(sequence_);
  }
  static void TearDownTestSuite() {
    delete sequence_;
    sequence_ = nullptr;
  }
  static sim::SimOptions options_;
  static SequenceJudge* sequence_;
};
sim::SimOptions FramesToEventsSim::options_;
SequenceJudge* FramesToEventsSim::sequence_ = nullptr;

TEST_F(FramesToEventsSim, ConvertedEventsMatchSimulatorRateAndPolarity) {
  ASSERT_NE(sequence_, nullptr);
  const SequenceJudge& sequence = *sequence_;
  ASSERT_GE(sequence.frames.size(), 40u);
  ASSERT_GT(sequence.truth.events, 100000u);

  const EventSynthesisConfig sensor = converterModel(options_);
  const Counts converted = convert(sequence, sensor);
  const double ratio = static_cast<double>(converted.events) / sequence.truth.events;
  std::printf("simulator: %zu events (%.3f ON); converted: %zu events (%.3f ON); rate ratio %.3f\n",
              sequence.truth.events, sequence.truth.onFraction(), converted.events, converted.onFraction(), ratio);
  EXPECT_GT(ratio, 1.0 / 1.5);
  EXPECT_LT(ratio, 1.5);
  EXPECT_NEAR(converted.onFraction(), sequence.truth.onFraction(), 0.1 * sequence.truth.onFraction());

  // Tuning aid: E2VINS_F2E_SWEEP=1 prints the figures over a grid of thresholds.
  if (std::getenv("E2VINS_F2E_SWEEP")) {
    const EventSynthesisConfig& sim = options_.events_config;
    std::printf("simulator thresholds %.3f/%.3f sigma %.3f refractory %g\n", sim.threshold_pos, sim.threshold_neg,
                sim.threshold_sigma, sim.refractory_period);
    for (double threshold : {0.18, 0.2, 0.22, 0.25, 0.3, 0.35}) {
      EventSynthesisConfig c = sensor;
      c.threshold_pos = c.threshold_neg = threshold;
      const Counts k = convert(sequence, c);
      std::printf("threshold %.2f: ratio %.3f ON %.3f\n", threshold,
                  static_cast<double>(k.events) / sequence.truth.events, k.onFraction());
    }
  }
}

// The map from converted events must come within 0.05 ROC AUC of the map
// from the simulator's events (the bar), and may not beat it by
// much. Interpolating along the flow keeps the event timing the mean-time
// metric relies on; per-pixel lines lost it (0.07-0.14 below on 6-10 s
// sequences, against 0.00-0.01 now; this short start of a sequence shows
// the largest gap measured, about 0.04).
TEST_F(FramesToEventsSim, DynamicityFromConvertedEventsIsInformative) {
  ASSERT_NE(sequence_, nullptr);
  const SequenceJudge& sequence = *sequence_;
  const double auc_truth = sequence.auc_truth.auc(), auc_converted = sequence.auc_converted.auc();
  std::printf("dynamicity ROC AUC over %d frames: simulator events %.3f, converted events %.3f\n",
              sequence.judged_frames, auc_truth, auc_converted);
  EXPECT_GE(sequence.judged_frames, 20);
  EXPECT_GT(auc_truth, 0.85);     // the dynamicity map's target, on true events
  EXPECT_GE(auc_converted, auc_truth - 0.05);
  EXPECT_LT(auc_converted, auc_truth + 0.02);
  std::printf("gap to the simulator's events: %.3f (target <= 0.05)\n", auc_truth - auc_converted);
}

}  // namespace
}  // namespace e2vins
