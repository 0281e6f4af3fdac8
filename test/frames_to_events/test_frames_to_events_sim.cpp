// Issue 3's check of the converter: on a short simulated VIODE-layout
// sequence, events converted from the 20 Hz frames against the simulator's
// own events (rendered at 500 Hz): rate within a factor of 1.5, fraction of
// ON events within 10 % (relative).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "e2vins/event_frontend/frames_to_events.h"
#include "e2vins/sim/sequence.h"

namespace e2vins {
namespace {

struct Counts {
  size_t events = 0, on = 0;
  double onFraction() const { return events ? static_cast<double>(on) / events : 0.0; }
};

class FrameCollector : public sim::SequenceSink {
 public:
  void onImu(const ImuSample&, const sim::BodyState&, const Eigen::Vector3d&, const Eigen::Vector3d&) override {}
  void onFrame(double t, const cv::Mat& image, const cv::Mat&, const sim::RenderOutput&) override {
    times.push_back(t);
    frames.push_back(image.clone());
  }
  void onEvents(double, const std::vector<Event>& events) override {
    for (const Event& e : events) {
      ++truth.events;
      truth.on += e.polarity ? 1 : 0;
    }
  }
  std::vector<double> times;
  std::vector<cv::Mat> frames;
  Counts truth;
};

Counts convert(const FrameCollector& sequence, const EventSynthesisConfig& config) {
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

TEST(FramesToEventsSim, ConvertedEventsMatchSimulatorRateAndPolarity) {
  sim::SimOptions options;
  options.layout = sim::LayoutKind::kViode;
  options.level = sim::DynamicLevel::kHigh;
  options.seed = 1;
  options.duration = 2.0;
  options.threads = 1;
  sim::SequenceGenerator generator(options);
  FrameCollector sequence;
  generator.run(&sequence);
  ASSERT_GE(sequence.frames.size(), 40u);
  ASSERT_GT(sequence.truth.events, 100000u);

  const EventSynthesisConfig defaults;  // what a config without synth_* keys gets
  const Counts converted = convert(sequence, defaults);
  const double ratio = static_cast<double>(converted.events) / sequence.truth.events;
  std::printf("simulator: %zu events (%.3f ON); converted: %zu events (%.3f ON); rate ratio %.3f\n",
              sequence.truth.events, sequence.truth.onFraction(), converted.events, converted.onFraction(), ratio);
  EXPECT_GT(ratio, 1.0 / 1.5);
  EXPECT_LT(ratio, 1.5);
  EXPECT_NEAR(converted.onFraction(), sequence.truth.onFraction(), 0.1 * sequence.truth.onFraction());

  // Tuning aid: E2VINS_F2E_SWEEP=1 prints the figures over a grid of thresholds.
  if (std::getenv("E2VINS_F2E_SWEEP")) {
    const EventSynthesisConfig& sim = options.events_config;
    std::printf("simulator thresholds %.3f/%.3f sigma %.3f refractory %g\n", sim.threshold_pos, sim.threshold_neg,
                sim.threshold_sigma, sim.refractory_period);
    for (double threshold : {0.18, 0.2, 0.22, 0.25, 0.3, 0.35}) {
      for (double refractory : {1e-4, 5e-4}) {
        EventSynthesisConfig c = defaults;
        c.threshold_pos = c.threshold_neg = threshold;
        c.refractory_period = refractory;
        const Counts k = convert(sequence, c);
        std::printf("threshold %.2f refractory %g: ratio %.3f ON %.3f\n", threshold, refractory,
                    static_cast<double>(k.events) / sequence.truth.events, k.onFraction());
      }
    }
  }
}

}  // namespace
}  // namespace e2vins
