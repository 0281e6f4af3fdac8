#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "e2vins/event_frontend/event_synthesis.h"

namespace e2vins {
namespace {

EventSynthesisConfig quietConfig(double threshold) {
  EventSynthesisConfig c;
  c.threshold_pos = threshold;
  c.threshold_neg = threshold;
  c.threshold_sigma = 0.0;
  c.refractory_period = 0.0;
  c.shot_noise_rate = 0.0;
  c.leak_rate = 0.0;
  return c;
}

cv::Mat constant(int w, int h, float v) { return cv::Mat(h, w, CV_32FC1, cv::Scalar(v)); }

std::vector<Event> feed(EventSynthesizer* s, const cv::Mat& img, double t, int threads = 1) {
  std::vector<Event> out;
  std::string error;
  EXPECT_TRUE(s->addSample(img, t, &out, &error, threads)) << error;
  return out;
}

TEST(EventSynthesis, BrighteningPixelFiresOnEventsAtInterpolatedTimes) {
  EventSynthesizer s(1, 1, quietConfig(0.2));
  EXPECT_TRUE(feed(&s, constant(1, 1, 0.0f), 0.0).empty());
  const auto on = feed(&s, constant(1, 1, 0.9f), 1.0);
  ASSERT_EQ(on.size(), 4u);  // 0.2, 0.4, 0.6, 0.8 crossed; 1.0 not reached
  for (size_t k = 0; k < on.size(); ++k) {
    EXPECT_TRUE(on[k].polarity);
    EXPECT_NEAR(on[k].t, 0.2 * (k + 1) / 0.9, 1e-6);
  }
  EXPECT_TRUE(feed(&s, constant(1, 1, 0.9f), 2.0).empty());
  // Reference is now 0.8: going 0.9 -> 0.5 crosses 0.6 once, 3/4 of the way.
  const auto off = feed(&s, constant(1, 1, 0.5f), 3.0);
  ASSERT_EQ(off.size(), 1u);
  EXPECT_FALSE(off[0].polarity);
  EXPECT_NEAR(off[0].t, 2.75, 1e-6);
}

TEST(EventSynthesis, CrossingsCarryAcrossSamples) {
  EventSynthesizer s(1, 1, quietConfig(0.25));
  feed(&s, constant(1, 1, 0.0f), 0.0);
  size_t total = 0;
  for (int k = 1; k <= 11; ++k) total += feed(&s, constant(1, 1, 0.1f * k), 0.1 * k).size();
  EXPECT_EQ(total, 4u);  // 0.25, 0.5, 0.75, 1.0 crossed on the way to 1.1
}

TEST(EventSynthesis, RefractoryPeriodIsRespected) {
  EventSynthesisConfig c = quietConfig(0.2);
  c.refractory_period = 0.004;
  EventSynthesizer s(1, 1, c);
  feed(&s, constant(1, 1, 0.0f), 0.0);
  const auto events = feed(&s, constant(1, 1, 2.0f), 0.01);  // 10 crossings without refractory
  ASSERT_GE(events.size(), 2u);
  EXPECT_LT(events.size(), 10u);
  EXPECT_NEAR(events[0].t, 0.001, 1e-9);
  EXPECT_NEAR(events[1].t, 0.005, 1e-9);  // blind until then, fires as soon as it can
  for (size_t k = 1; k < events.size(); ++k) EXPECT_GE(events[k].t - events[k - 1].t, c.refractory_period - 1e-12);
}

TEST(EventSynthesis, RefractoryHoldsPerPixelWithNoiseAndTexture) {
  EventSynthesisConfig c;
  c.threshold_pos = c.threshold_neg = 0.15;
  c.refractory_period = 0.003;
  c.shot_noise_rate = 20.0;
  c.leak_rate = 2.0;
  EventSynthesizer s(32, 24, c);
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 0.5f);
  std::map<int, double> last;
  for (int k = 0; k <= 200; ++k) {
    cv::Mat img(24, 32, CV_32FC1);
    for (int i = 0; i < img.rows * img.cols; ++i) img.at<float>(i) = std::sin(0.05f * k + i) + 0.2f * n(rng);
    for (const Event& e : feed(&s, img, 0.001 * k, 2)) {
      const int key = e.y * 32 + e.x;
      auto it = last.find(key);
      if (it != last.end()) {
        ASSERT_GE(e.t - it->second, c.refractory_period - 1e-12);
      }
      last[key] = e.t;
    }
  }
  EXPECT_GT(last.size(), 100u);
}

TEST(EventSynthesis, DeterministicFromSeedAndThreadCount) {
  EventSynthesisConfig c;
  c.threshold_pos = c.threshold_neg = 0.2;
  c.shot_noise_rate = 5.0;
  c.leak_rate = 1.0;
  c.seed = 42;
  auto run = [](const EventSynthesisConfig& cfg, int threads) {
    EventSynthesizer s(40, 30, cfg);
    std::vector<Event> all;
    for (int k = 0; k <= 50; ++k) {
      cv::Mat img(30, 40, CV_32FC1);
      for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) img.at<float>(y, x) = std::sin(0.3f * x + 0.1f * k) * std::cos(0.2f * y);
      std::string error;
      EXPECT_TRUE(s.addSample(img, 0.002 * k, &all, &error, threads));
    }
    return all;
  };
  const auto a = run(c, 1), b = run(c, 3);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 100u);
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].t, b[i].t);
    ASSERT_EQ(a[i].x, b[i].x);
    ASSERT_EQ(a[i].y, b[i].y);
    ASSERT_EQ(a[i].polarity, b[i].polarity);
  }
  for (size_t i = 1; i < a.size(); ++i) ASSERT_LE(a[i - 1].t, a[i].t);
  c.seed = 43;
  const auto d = run(c, 1);
  bool differs = d.size() != a.size();
  for (size_t i = 0; !differs && i < a.size(); ++i) differs = a[i].t != d[i].t || a[i].x != d[i].x;
  EXPECT_TRUE(differs);
}

TEST(EventSynthesis, ThresholdSpreadMatchesConfig) {
  EventSynthesisConfig c;
  c.threshold_pos = 0.3;
  c.threshold_neg = 0.25;
  c.threshold_sigma = 0.03;
  EventSynthesizer s(100, 100, c);
  double sum = 0, sq = 0, sum_off = 0;
  for (int y = 0; y < 100; ++y) {
    for (int x = 0; x < 100; ++x) {
      sum += s.thresholdOn(x, y);
      sq += s.thresholdOn(x, y) * s.thresholdOn(x, y);
      sum_off += s.thresholdOff(x, y);
    }
  }
  const double mean = sum / 1e4, sd = std::sqrt(sq / 1e4 - mean * mean);
  EXPECT_NEAR(mean, 0.3, 0.002);
  EXPECT_NEAR(sd, 0.03, 0.002);
  EXPECT_NEAR(sum_off / 1e4, 0.25, 0.002);
}

TEST(EventSynthesis, ShotAndLeakNoiseRates) {
  EventSynthesisConfig shot = quietConfig(0.3);
  shot.shot_noise_rate = 10.0;
  EventSynthesizer s(50, 50, shot);
  size_t count = 0, on = 0;
  feed(&s, constant(50, 50, 0.0f), 0.0);
  for (int k = 1; k <= 20; ++k) {
    for (const Event& e : feed(&s, constant(50, 50, 0.0f), 0.05 * k)) {
      ++count;
      on += e.polarity;
    }
  }
  EXPECT_NEAR(count, 25000.0, 25000.0 * 0.03);  // 10 Hz x 2500 px x 1 s
  EXPECT_NEAR(static_cast<double>(on) / count, 0.5, 0.02);

  EventSynthesisConfig leak = quietConfig(0.3);
  leak.leak_rate = 1.0;
  EventSynthesizer l(20, 20, leak);
  size_t leaks = 0, leak_on = 0;
  feed(&l, constant(20, 20, -1.0f), 0.0);
  for (int k = 1; k <= 100; ++k) {
    for (const Event& e : feed(&l, constant(20, 20, -1.0f), 0.1 * k)) {
      ++leaks;
      leak_on += e.polarity;
    }
  }
  EXPECT_NEAR(leaks, 4000.0, 4000.0 * 0.05);  // 1 Hz x 400 px x 10 s
  EXPECT_EQ(leak_on, leaks);                  // leak only ever brightens
}

TEST(EventSynthesis, RejectsBadInputWithOneLineError) {
  EventSynthesizer s(4, 3, quietConfig(0.2));
  std::vector<Event> out;
  std::string error;
  EXPECT_FALSE(s.addSample(cv::Mat(3, 5, CV_32FC1, cv::Scalar(0)), 0.0, &out, &error));
  EXPECT_NE(error.find("4x3"), std::string::npos) << error;
  EXPECT_FALSE(s.addSample(cv::Mat(3, 4, CV_8UC1, cv::Scalar(0)), 0.0, &out, &error));
  EXPECT_TRUE(s.addSample(constant(4, 3, 0.0f), 1.0, &out, &error));
  EXPECT_FALSE(s.addSample(constant(4, 3, 1.0f), 1.0, &out, &error));
  EXPECT_NE(error.find("not after"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos);
  EXPECT_TRUE(out.empty());
  EXPECT_THROW(EventSynthesizer(0, 3, quietConfig(0.2)), std::invalid_argument);
  EXPECT_THROW(EventSynthesizer(4, 3, quietConfig(-0.1)), std::invalid_argument);
}

TEST(EventSynthesis, LogIntensityOfEightBitAndColour) {
  cv::Mat grey(2, 2, CV_8UC1, cv::Scalar(255));
  const cv::Mat l = EventSynthesizer::toLogIntensity(grey, 1e-3);
  ASSERT_EQ(l.type(), CV_32FC1);
  EXPECT_NEAR(l.at<float>(0, 0), std::log(1.001), 1e-6);
  cv::Mat bgr(2, 2, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_NEAR(EventSynthesizer::toLogIntensity(bgr, 1e-3).at<float>(1, 1), std::log(1e-3), 1e-5);
}

}  // namespace
}  // namespace e2vins
