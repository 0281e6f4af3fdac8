#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "e2vins/event_frontend/event_synthesis.h"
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
    for (int x = 0; x < w; ++x) expected += static_cast<long>(std::floor(delta / f.thresholdOn(x, y)));
  }
  long on = 0;
  for (const Event& e : all) on += e.polarity ? 1 : 0;
  EXPECT_EQ(on, static_cast<long>(all.size()));  // nothing dims
  // Float rounding may flip a pixel sitting exactly on a multiple of its threshold.
  EXPECT_NEAR(static_cast<double>(on), static_cast<double>(expected), 0.002 * expected);
  EXPECT_GT(expected, 10L * w * h);  // about 10 per pixel for ln(8)/0.2
}

// A vertical step edge moving right: dark left side sweeps over bright
// pixels (OFF events) and, with per-pixel lines, only the swept columns fire.
void checkMovingEdge(bool dark_left) {
  const int w = 64, h = 16;
  FramesToEvents f(w, h, quietConfig(0.15, 0.02), FramesToEvents::kDefaultSubsteps, true, FrameInterpolation::kLinear);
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

// A random texture with detail at several scales, as natural images have
// (coarse-to-fine flow needs the coarse ones), 8-bit in [30, 230].
cv::Mat randomTexture(int w, int h, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat sum = cv::Mat::zeros(h, w, CV_32F);
  for (double sigma : {1.5, 4.0, 10.0, 25.0}) {
    cv::Mat octave(h, w, CV_32F);
    rng.fill(octave, cv::RNG::UNIFORM, -1.0, 1.0);
    cv::GaussianBlur(octave, octave, cv::Size(0, 0), sigma);
    cv::normalize(octave, octave, -1.0, 1.0, cv::NORM_MINMAX);
    sum += octave;
  }
  cv::Mat texture;
  cv::normalize(sum, texture, 30, 230, cv::NORM_MINMAX, CV_8U);
  return texture;
}

// The w x h view of texture shifted left by `shift` px (sub-pixel: bilinear).
cv::Mat shiftedView(const cv::Mat& texture, double shift, int w, int h) {
  const cv::Mat move = (cv::Mat_<double>(2, 3) << 1, 0, shift, 0, 1, 0);
  cv::Mat view;
  cv::warpAffine(texture, view, move, cv::Size(w, h), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
  return view;
}

// Sharpness of the events of (t_end - window, t_end] moved to t_end along
// the known image motion (the texture moves left at velocity px/s, so
// x' = x - velocity (t_end - t)): sum C^2 / sum C of the count image, i.e.
// how many events share an event's pixel. Correct timing stacks the events
// of one texture edge on few pixels.
double compensatedSharpness(const std::vector<Event>& events, double t_end, double window, double velocity, int w,
                            int h) {
  cv::Mat count = cv::Mat::zeros(h, w, CV_64F);
  for (const Event& e : events) {
    if (!(e.t > t_end - window && e.t <= t_end)) continue;
    const int x = static_cast<int>(std::lround(e.x - velocity * (t_end - e.t)));
    if (x >= 0 && x < w) count.at<double>(e.y, x) += 1.0;
  }
  const double sum = cv::sum(count)[0];
  return sum > 0 ? count.dot(count) / sum : 0.0;
}

// The texture moving left at constant speed, seen by the converter at 20 Hz
// and, as ground truth, by the synthesizer fed the finely rendered motion
// (as the simulator renders its events). Along the flow, events keep their
// timing: after motion compensation they stack as sharply as the true ones,
// and as many fire, given sub-samples fine enough (1 px of motion each);
// the default step (coarser, for speed) loses some of both. Per-pixel
// lines fade each edge in place and lose much more (the gap the dynamicity
// map suffered from).
TEST(FramesToEvents, FlowInterpolationKeepsTheEventTimingOfMovingTexture) {
  const int w = 320, h = 240, frames = 6, fine = 48;
  const double dt = 0.05, shift_per_frame = 18.0, velocity = shift_per_frame / dt;
  const cv::Mat texture = randomTexture(w + 200, h, 5);
  const EventSynthesisConfig config = quietConfig(0.15, 0.02);

  EventSynthesizer truth(w, h, config);
  std::vector<Event> true_events;
  std::string error;
  for (int s = 0; s <= (frames - 1) * fine; ++s) {
    const double t = dt * s / fine;
    const cv::Mat log_view = EventSynthesizer::toLogIntensity(shiftedView(texture, velocity * t, w, h), config.log_eps);
    ASSERT_TRUE(truth.addSample(log_view, t, &true_events, &error)) << error;
  }
  FramesToEvents fine_flow(w, h, config, FramesToEvents::kDefaultSubsteps, true, FrameInterpolation::kFlow);
  fine_flow.setFlowStep(1.0);
  FramesToEvents flow(w, h, config, FramesToEvents::kDefaultSubsteps, true, FrameInterpolation::kFlow);
  FramesToEvents linear(w, h, config, FramesToEvents::kDefaultSubsteps, true, FrameInterpolation::kLinear);
  std::vector<Event> fine_events, flow_events, linear_events;
  for (int k = 0; k < frames; ++k) {
    const cv::Mat frame = shiftedView(texture, shift_per_frame * k, w, h);
    const auto a = feed(&fine_flow, frame, dt * k), b = feed(&flow, frame, dt * k), c = feed(&linear, frame, dt * k);
    EXPECT_TRUE(sortedWithin(a, dt * (k - 1), dt * k));
    fine_events.insert(fine_events.end(), a.begin(), a.end());
    flow_events.insert(flow_events.end(), b.begin(), b.end());
    linear_events.insert(linear_events.end(), c.begin(), c.end());
  }
  // About one sub-sample per flow step of the motion (the flow is estimated,
  // and its 98th percentile sets the count).
  EXPECT_NEAR(fine_flow.lastSubsteps(), shift_per_frame, 0.2 * shift_per_frame + 1.0);
  EXPECT_NEAR(flow.lastSubsteps(), std::ceil(shift_per_frame / FramesToEvents::kDefaultFlowStep), 1.0);

  const double t_end = dt * (frames - 1), window = 0.03;
  auto sharpness = [&](const std::vector<Event>& events) {
    return compensatedSharpness(events, t_end, window, velocity, w, h);
  };
  const double truth_sharpness = sharpness(true_events);
  const double n = static_cast<double>(true_events.size());
  std::printf("events / truth: 1-px flow %.3f, default flow %.3f, linear %.3f; compensated sharpness / truth "
              "(%.2f): %.3f, %.3f, %.3f\n",
              fine_events.size() / n, flow_events.size() / n, linear_events.size() / n, truth_sharpness,
              sharpness(fine_events) / truth_sharpness, sharpness(flow_events) / truth_sharpness,
              sharpness(linear_events) / truth_sharpness);
  ASSERT_GT(true_events.size(), static_cast<size_t>(w * h));
  EXPECT_NEAR(fine_events.size() / n, 1.0, 0.1);
  EXPECT_GT(sharpness(fine_events), 0.9 * truth_sharpness);
  EXPECT_GT(flow_events.size() / n, 0.6);
  EXPECT_GT(sharpness(flow_events), 0.6 * truth_sharpness);
  EXPECT_GT(sharpness(flow_events), 1.4 * sharpness(linear_events));
}

// A static camera over texture: (almost) no flow, so the floor of
// sub-samples; a larger shift asks for about one per flow step.
TEST(FramesToEvents, FlowSubstepsFollowTheMotion) {
  const int w = 320, h = 240;
  const cv::Mat texture = randomTexture(w + 100, h, 9);
  FramesToEvents f(w, h, quietConfig(0.2, 0.0), 2, true, FrameInterpolation::kFlow);
  feed(&f, shiftedView(texture, 0.0, w, h), 0.0);
  feed(&f, shiftedView(texture, 0.0, w, h), 0.05);
  EXPECT_EQ(f.lastSubsteps(), 2);
  // Within what the flow follows at this size (~30 px per frame).
  const double shift = 24.0;
  feed(&f, shiftedView(texture, shift, w, h), 0.1);
  const int expected = static_cast<int>(std::ceil(shift / FramesToEvents::kDefaultFlowStep));
  EXPECT_NEAR(f.lastSubsteps(), expected, 1);
  f.setFlowStep(0.5 * FramesToEvents::kDefaultFlowStep);
  feed(&f, shiftedView(texture, 2.0 * shift, w, h), 0.15);
  EXPECT_NEAR(f.lastSubsteps(), 2 * expected, 2);
  EXPECT_THROW(f.setFlowStep(0.0), std::invalid_argument);
}

// Frames larger than a tile: the tiles' events come out as one time-sorted
// stream in frame coordinates, every pixel with its own thresholds.
TEST(FramesToEvents, TiledFrameGivesOneSortedStream) {
  const int w = 2 * FramesToEvents::kTileSize + 10, h = FramesToEvents::kTileSize + 7;
  FramesToEvents f(w, h, quietConfig(0.2, 0.03), FramesToEvents::kDefaultSubsteps, true, FrameInterpolation::kLinear);
  feed(&f, cv::Mat(h, w, CV_8UC1, cv::Scalar(20)), 0.0);
  const auto events = feed(&f, cv::Mat(h, w, CV_8UC1, cv::Scalar(200)), 0.05);
  EXPECT_TRUE(sortedWithin(events, 0.0, 0.05));
  cv::Mat fired = cv::Mat::zeros(h, w, CV_32S);
  for (const Event& e : events) {
    ASSERT_LT(e.x, w);
    ASSERT_LT(e.y, h);
    fired.at<int>(e.y, e.x) += 1;
  }
  const double step = std::log(200 / 255.0 + 1e-3) - std::log(20 / 255.0 + 1e-3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      ASSERT_EQ(fired.at<int>(y, x), static_cast<int>(std::floor(step / f.thresholdOn(x, y)))) << x << "," << y;
    }
  }
  // Tiles draw their own thresholds: the first rows of two tiles differ.
  int same = 0;
  for (int x = 0; x < 16; ++x) same += f.thresholdOn(x, 0) == f.thresholdOn(FramesToEvents::kTileSize + x, 0) ? 1 : 0;
  EXPECT_LT(same, 4);
}

std::vector<Event> noisyRun(unsigned seed, FrameInterpolation interpolation) {
  EventSynthesisConfig c;
  c.seed = seed;
  c.shot_noise_rate = 5.0;
  c.leak_rate = 1.0;
  FramesToEvents f(48, 32, c, FramesToEvents::kDefaultSubsteps, true, interpolation);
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
  for (FrameInterpolation interpolation : {FrameInterpolation::kFlow, FrameInterpolation::kLinear}) {
    cv::theRNG().state = 7;
    const auto a = noisyRun(3, interpolation);
    cv::theRNG().state = 7;
    const auto b = noisyRun(3, interpolation);
    cv::theRNG().state = 7;
    const auto c = noisyRun(4, interpolation);
    ASSERT_FALSE(a.empty());
    EXPECT_TRUE(sameEvents(a, b));
    EXPECT_FALSE(sameEvents(a, c));
  }
}

TEST(FramesToEvents, LinearSubstepsFollowTheLargestChange) {
  FramesToEvents f(8, 8, quietConfig(0.2, 0.0), 4, true, FrameInterpolation::kLinear);
  feed(&f, cv::Mat(8, 8, CV_8UC1, cv::Scalar(200)), 0.0);
  feed(&f, cv::Mat(8, 8, CV_8UC1, cv::Scalar(198)), 0.05);
  EXPECT_EQ(f.lastSubsteps(), 4);  // small change: the floor
  feed(&f, cv::Mat(8, 8, CV_8UC1, cv::Scalar(5)), 0.1);
  const int expected = static_cast<int>(std::ceil(std::log((198 / 255.0 + 1e-3) / (5 / 255.0 + 1e-3)) / 0.2));
  EXPECT_EQ(f.lastSubsteps(), expected);

  FramesToEvents fixed(8, 8, quietConfig(0.2, 0.0), 4, false, FrameInterpolation::kLinear);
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
