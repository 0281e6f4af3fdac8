#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "e2vins/event_frontend/frames_to_events.h"

namespace e2vins {
namespace {

EventSynthesisConfig quietConfig(double threshold, double sigma) {
  EventSynthesisConfig c;
  c.threshold_pos = threshold;
  c.threshold_neg = threshold;
  c.threshold_sigma = sigma;
  c.refractory_period = 0.0;
  c.shot_noise_rate = 0.0;
  c.leak_rate = 0.0;
  return c;
}

std::vector<Event> feed(FramesToEvents* f, const cv::Mat& frame, double t) {
  std::vector<Event> out;
  std::string error;
  EXPECT_TRUE(f->addFrame(frame, t, &out, &error)) << error;
  return out;
}

bool sortedWithin(const std::vector<Event>& events, double t0, double t1) {
  for (size_t k = 0; k < events.size(); ++k) {
    if (!(events[k].t > t0 && events[k].t <= t1)) return false;
    if (k > 0 && events[k].t < events[k - 1].t) return false;
  }
  return true;
}

TEST(FramesToEvents, BrighteningRampGivesExpectedOnCount) {
  const int w = 40, h = 30;
  const EventSynthesisConfig config = quietConfig(0.2, 0.03);
  FramesToEvents f(w, h, config);
  const double i0 = 0.1, i1 = 0.8;
  const int frames = 10;
  std::vector<Event> all;
  for (int k = 0; k <= frames; ++k) {
    const double intensity = i0 + (i1 - i0) * k / frames;
    cv::Mat frame(h, w, CV_32FC1, cv::Scalar(intensity));
    const auto events = feed(&f, frame, 0.05 * k);
    EXPECT_TRUE(sortedWithin(events, 0.05 * (k - 1), 0.05 * k));
    all.insert(all.end(), events.begin(), events.end());
  }
  const double delta = std::log(i1 + config.log_eps) - std::log(i0 + config.log_eps);
  long expected = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) expected += static_cast<long>(std::floor(delta / f.synthesizer().thresholdOn(x, y)));
  }
  long on = 0;
  for (const Event& e : all) on += e.polarity ? 1 : 0;
  EXPECT_EQ(on, static_cast<long>(all.size()));  // nothing dims
  // Float rounding may flip a pixel sitting exactly on a multiple of its threshold.
  EXPECT_NEAR(static_cast<double>(on), static_cast<double>(expected), 0.002 * expected);
  EXPECT_GT(expected, 10L * w * h);  // about 10 per pixel for ln(8)/0.2
}

// A vertical step edge moving right: dark left side sweeps over bright
// pixels (OFF events) and only the swept columns fire.
void checkMovingEdge(bool dark_left) {
  const int w = 64, h = 16;
  FramesToEvents f(w, h, quietConfig(0.15, 0.02));
  const int start = 10, step = 3, frames = 12;
  const uchar left = dark_left ? 40 : 220, right = dark_left ? 220 : 40;
  size_t total = 0;
  for (int k = 0; k <= frames; ++k) {
    cv::Mat frame(h, w, CV_8UC1, cv::Scalar(right));
    frame.colRange(0, start + step * k).setTo(left);
    const auto events = feed(&f, frame, 0.05 * k);
    for (const Event& e : events) {
      // Column c turns at frame k when start + step k > c >= start + step (k-1).
      EXPECT_GE(e.x, start + step * (k - 1));
      EXPECT_LT(e.x, start + step * k);
      EXPECT_EQ(e.polarity, !dark_left);
    }
    total += events.size();
  }
  // Every swept pixel fires floor(ln(220/40 + eps) / C) ~ 11 times.
  EXPECT_GT(total, static_cast<size_t>(8 * step * frames * h));
}

TEST(FramesToEvents, MovingEdgeDarkeningGivesOffEventsOnItsPath) { checkMovingEdge(true); }
TEST(FramesToEvents, MovingEdgeBrighteningGivesOnEventsOnItsPath) { checkMovingEdge(false); }

// Flow mode on a shifted texture: events appear, polarity is balanced, and
// the last sub-sample is the frame itself (nothing left pending).
TEST(FramesToEvents, FlowInterpolationRunsOnMovingTexture) {
  const int w = 160, h = 120;
  cv::Mat texture(h, w + 40, CV_8UC1);
  cv::RNG rng(5);
  rng.fill(texture, cv::RNG::UNIFORM, 30, 230);
  cv::GaussianBlur(texture, texture, cv::Size(9, 9), 2.5);
  FramesToEvents f(w, h, quietConfig(0.15, 0.0), FramesToEvents::kDefaultSubsteps, true, FrameInterpolation::kFlow);
  size_t total = 0, on = 0;
  for (int k = 0; k <= 5; ++k) {
    for (const Event& e : feed(&f, texture(cv::Rect(3 * k, 0, w, h)).clone(), 0.05 * k)) {
      ++total;
      on += e.polarity ? 1 : 0;
    }
  }
  EXPECT_GT(total, static_cast<size_t>(w * h / 10));  // ~0.16 per pixel measured
  EXPECT_NEAR(static_cast<double>(on) / total, 0.5, 0.1);
  EXPECT_GE(f.lastSubsteps(), FramesToEvents::kDefaultSubsteps);
}

std::vector<Event> noisyRun(unsigned seed) {
  EventSynthesisConfig c;
  c.seed = seed;
  c.shot_noise_rate = 5.0;
  c.leak_rate = 1.0;
  FramesToEvents f(48, 32, c);
  std::vector<Event> all;
  for (int k = 0; k <= 8; ++k) {
    cv::Mat frame(32, 48, CV_8UC3);
    cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(255));  // cv::theRNG is reset per call below
    const auto events = feed(&f, frame, 0.05 * k);
    all.insert(all.end(), events.begin(), events.end());
  }
  return all;
}

bool sameEvents(const std::vector<Event>& a, const std::vector<Event>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k) {
    if (a[k].t != b[k].t || a[k].x != b[k].x || a[k].y != b[k].y || a[k].polarity != b[k].polarity) return false;
  }
  return true;
}

TEST(FramesToEvents, DeterministicFromTheSeed) {
  cv::theRNG().state = 7;
  const auto a = noisyRun(3);
  cv::theRNG().state = 7;
  const auto b = noisyRun(3);
  cv::theRNG().state = 7;
  const auto c = noisyRun(4);
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(sameEvents(a, b));
  EXPECT_FALSE(sameEvents(a, c));
}

TEST(FramesToEvents, AdaptiveSubstepsFollowTheLargestChange) {
  FramesToEvents f(8, 8, quietConfig(0.2, 0.0), 4, true);
  feed(&f, cv::Mat(8, 8, CV_8UC1, cv::Scalar(200)), 0.0);
  feed(&f, cv::Mat(8, 8, CV_8UC1, cv::Scalar(198)), 0.05);
  EXPECT_EQ(f.lastSubsteps(), 4);  // small change: the floor
  feed(&f, cv::Mat(8, 8, CV_8UC1, cv::Scalar(5)), 0.1);
  const int expected = static_cast<int>(std::ceil(std::log((198 / 255.0 + 1e-3) / (5 / 255.0 + 1e-3)) / 0.2));
  EXPECT_EQ(f.lastSubsteps(), expected);

  FramesToEvents fixed(8, 8, quietConfig(0.2, 0.0), 4, false);
  feed(&fixed, cv::Mat(8, 8, CV_8UC1, cv::Scalar(200)), 0.0);
  feed(&fixed, cv::Mat(8, 8, CV_8UC1, cv::Scalar(5)), 0.05);
  EXPECT_EQ(fixed.lastSubsteps(), 4);
}

TEST(FramesToEvents, SixteenBitAndEightBitAgree) {
  FramesToEvents a(4, 4, quietConfig(0.2, 0.0)), b(4, 4, quietConfig(0.2, 0.0));
  feed(&a, cv::Mat(4, 4, CV_8UC1, cv::Scalar(20)), 0.0);
  feed(&b, cv::Mat(4, 4, CV_16UC1, cv::Scalar(20 * 257)), 0.0);
  EXPECT_EQ(feed(&a, cv::Mat(4, 4, CV_8UC1, cv::Scalar(200)), 0.05).size(),
            feed(&b, cv::Mat(4, 4, CV_16UC1, cv::Scalar(200 * 257)), 0.05).size());
}

TEST(FramesToEvents, BadInputIsRefusedWithOneLine) {
  FramesToEvents f(8, 6, quietConfig(0.2, 0.0));
  std::vector<Event> out;
  std::string error;
  EXPECT_FALSE(f.addFrame(cv::Mat(6, 8, CV_8UC4, cv::Scalar::all(1)), 0.0, &out, &error));
  EXPECT_NE(error.find("unsupported frame type"), std::string::npos) << error;
  EXPECT_FALSE(f.addFrame(cv::Mat(5, 8, CV_8UC1, cv::Scalar(1)), 0.0, &out, &error));
  EXPECT_NE(error.find("8x5"), std::string::npos) << error;
  EXPECT_FALSE(f.addFrame(cv::Mat(), 0.0, &out, &error));
  EXPECT_FALSE(f.initialized());
  ASSERT_TRUE(f.addFrame(cv::Mat(6, 8, CV_8UC1, cv::Scalar(10)), 1.0, &out, &error)) << error;
  EXPECT_FALSE(f.addFrame(cv::Mat(6, 8, CV_8UC1, cv::Scalar(250)), 1.0, &out, &error));
  EXPECT_NE(error.find("not after"), std::string::npos) << error;
  EXPECT_FALSE(f.addFrame(cv::Mat(6, 8, CV_8UC1, cv::Scalar(250)), std::nan(""), &out, &error));
  EXPECT_TRUE(out.empty());
  // State unchanged: the next good frame still sees the whole 10 -> 250 step.
  ASSERT_TRUE(f.addFrame(cv::Mat(6, 8, CV_8UC1, cv::Scalar(250)), 1.05, &out, &error)) << error;
  const double step = std::log(250 / 255.0 + 1e-3) - std::log(10 / 255.0 + 1e-3);
  EXPECT_EQ(out.size(), 8u * 6u * static_cast<size_t>(std::floor(step / 0.2)));

  EXPECT_THROW(FramesToEvents(8, 6, quietConfig(0.2, 0.0), 0), std::invalid_argument);
  EXPECT_THROW(FramesToEvents(0, 6, quietConfig(0.2, 0.0)), std::invalid_argument);
  EXPECT_THROW(FramesToEvents(8, 6, quietConfig(-1.0, 0.0)), std::invalid_argument);
}

TEST(FramesToEvents, PacketsCoverTheIntervalInOrder) {
  std::vector<Event> events;
  for (int k = 1; k <= 100; ++k) events.push_back(Event{10.0 + 0.0005 * k, 1, 2, k % 2 == 0});
  const auto chunks = splitIntoPackets(events, 10.0, 10.05, 0.01);
  ASSERT_EQ(chunks.size(), 5u);
  size_t total = 0;
  for (size_t k = 0; k < chunks.size(); ++k) {
    const double lo = 10.0 + 0.01 * k, hi = 10.0 + 0.01 * (k + 1);
    ASSERT_FALSE(chunks[k].events.empty());
    EXPECT_TRUE(sortedWithin(chunks[k].events, lo - 1e-12, hi + 1e-12));
    EXPECT_EQ(chunks[k].stamp, chunks[k].events.back().t);
    total += chunks[k].events.size();
  }
  EXPECT_EQ(total, events.size());
  // A 33 ms interval: 4 chunks of 8.25 ms; empty ones are stamped with their end.
  const auto sparse = splitIntoPackets({Event{0.001, 0, 0, true}}, 0.0, 0.033, 0.01);
  ASSERT_EQ(sparse.size(), 4u);
  EXPECT_EQ(sparse[0].events.size(), 1u);
  EXPECT_NEAR(sparse[1].stamp, 0.0165, 1e-12);
  EXPECT_NEAR(sparse[3].stamp, 0.033, 1e-12);
}

}  // namespace
}  // namespace e2vins
