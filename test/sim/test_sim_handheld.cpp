// The handheld profile's sensors: clock faults drawn in their ranges and
// delivered as drawn, the misstated IMU noise as the config states it, the
// rolling shutter row by row, and the command line that forces each part.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "e2vins/common/config.h"
#include "e2vins/sim/outputs.h"
#include "e2vins/sim/sequence.h"

namespace e2vins {
namespace sim {
namespace {

TEST(HandheldClock, DrawsAreInTheirRanges) {
  int positive_td = 0;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    const SensorClock c = drawSensorClock(seed);
    EXPECT_LE(std::abs(c.td), 0.06);
    positive_td += c.td > 0.0;
    EXPECT_GE(c.stamp_jitter, 0.001);
    EXPECT_LE(c.stamp_jitter, 0.003);
    EXPECT_GE(c.drop_rate, 0.01);
    EXPECT_LE(c.drop_rate, 0.05);
    EXPECT_LE(std::abs(c.rate_scale - 1.0), 0.03);
    EXPECT_LE(c.rate_wobble, 0.05);
    EXPECT_GE(c.imu_jitter, 0.05);
    EXPECT_LE(c.imu_jitter, 0.2);
    EXPECT_FALSE(c.ideal());
  }
  EXPECT_GT(positive_td, 30);  // both signs
  EXPECT_LT(positive_td, 70);
}

// Over 10 minutes the schedule shows what was drawn: stamps = t - td +
// jitter of the drawn sigma, the drop rate, the mean frame rate, and IMU
// intervals within +-jitter of the nominal one.
TEST(HandheldClock, SchedulesShowTheDrawnFaults) {
  const SensorClock c = drawSensorClock(11);
  const double readout = 0.02, duration = 600.0;
  const std::vector<FrameTime> frames = frameTimes(c, 20.0, duration, 0.5 * readout);
  ASSERT_GT(frames.size(), 10000u);
  double sum2 = 0.0, max_jitter = 0.0;
  size_t dropped = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const FrameTime& f = frames[k];
    EXPECT_EQ(f.index, static_cast<long>(k));
    const double jitter = f.stamp - (f.t - c.td);
    sum2 += jitter * jitter;
    max_jitter = std::max(max_jitter, std::abs(jitter));
    dropped += f.dropped;
    if (k) {
      EXPECT_GT(f.stamp, frames[k - 1].stamp);
      const double dt = f.t - frames[k - 1].t;
      EXPECT_GT(dt, 1.0 / (20.0 * c.rate_scale * (1.0 + c.rate_wobble)) - 1e-12);
      EXPECT_LT(dt, 1.0 / (20.0 * c.rate_scale * (1.0 - c.rate_wobble)) + 1e-12);
    }
  }
  EXPECT_GE(frames.front().t - 0.5 * readout, 0.0);
  EXPECT_LE(frames.back().t + 0.5 * readout, duration);
  EXPECT_GE(frames.front().stamp, 0.0);
  EXPECT_NEAR(std::sqrt(sum2 / frames.size()), c.stamp_jitter, 0.05 * c.stamp_jitter);
  EXPECT_LE(max_jitter, 3.0 * c.stamp_jitter + 1e-12);
  EXPECT_NEAR(static_cast<double>(dropped) / frames.size(), c.drop_rate, 0.006);
  const double mean_rate = (frames.size() - 1) / (frames.back().t - frames.front().t);
  EXPECT_NEAR(mean_rate, 20.0 * c.rate_scale, 0.01 * 20.0 * c.rate_wobble + 0.02);

  const std::vector<double> imu = imuTimes(c, 200.0, duration);
  double lo = 1.0, hi = 0.0;
  for (size_t k = 1; k < imu.size(); ++k) {
    lo = std::min(lo, imu[k] - imu[k - 1]);
    hi = std::max(hi, imu[k] - imu[k - 1]);
  }
  EXPECT_NEAR(imu.size() / duration, 200.0, 1.0);
  EXPECT_GE(lo, 0.005 * (1.0 - c.imu_jitter) - 1e-12);
  EXPECT_LE(hi, 0.005 * (1.0 + c.imu_jitter) + 1e-12);
  EXPECT_LT(lo, 0.005 * (1.0 - 0.9 * c.imu_jitter));  // the spread is used
  EXPECT_GT(hi, 0.005 * (1.0 + 0.9 * c.imu_jitter));
}

TEST(HandheldImuNoise, FactorIsLogUniformAndPerSampleMatchesTheEstimatorsVariances) {
  double log_sum = 0.0, lo = 1e9, hi = 0.0;
  int per_sample = 0;
  const int n = 400;
  for (uint64_t seed = 0; seed < n; ++seed) {
    const ImuNoiseStatement s = drawImuNoiseStatement(seed);
    log_sum += std::log(s.factor);
    lo = std::min(lo, s.factor);
    hi = std::max(hi, s.factor);
    per_sample += s.convention == ImuNoiseConvention::kPerSample;
  }
  EXPECT_GE(lo, 0.05);
  EXPECT_LE(hi, 20.0);
  EXPECT_LT(lo, 0.08);  // the whole range is drawn
  EXPECT_GT(hi, 12.0);
  EXPECT_NEAR(log_sum / n, 0.0, 0.3);  // log-uniform around x1 (sd of the mean 0.087)
  EXPECT_GT(per_sample, n / 2 - 50);
  EXPECT_LT(per_sample, n / 2 + 50);

  // Per sample at 200 Hz: the estimator's white variance per step (n_ps^2 / 2)
  // and walk variance (w_ps^2 dt^2) equal the densities' n^2 / dt and w^2 dt.
  ImuNoise truth;
  const ImuNoiseStatement stated{3.0, ImuNoiseConvention::kPerSample};
  const StatedImuNoise ps = statedImuNoise(truth, stated);
  const double dt = 1.0 / truth.rate, f2 = 9.0;
  EXPECT_NEAR(0.5 * ps.acc_n * ps.acc_n, f2 * truth.acc_n * truth.acc_n / dt, 1e-12);
  EXPECT_NEAR(0.5 * ps.gyr_n * ps.gyr_n, f2 * truth.gyr_n * truth.gyr_n / dt, 1e-12);
  EXPECT_NEAR(ps.acc_w * ps.acc_w * dt * dt, f2 * truth.acc_w * truth.acc_w * dt, 1e-18);
  EXPECT_NEAR(ps.gyr_w * ps.gyr_w * dt * dt, f2 * truth.gyr_w * truth.gyr_w * dt, 1e-18);
  const StatedImuNoise c = statedImuNoise(truth, {0.1, ImuNoiseConvention::kContinuous});
  EXPECT_DOUBLE_EQ(c.acc_n, 0.1 * truth.acc_n);
  EXPECT_DOUBLE_EQ(c.gyr_w, 0.1 * truth.gyr_w);
}

SimOptions handheldRun(uint64_t seed, double duration) {
  SimOptions o;
  o.layout = LayoutKind::kEcmd;
  o.level = DynamicLevel::kNone;
  o.seed = seed;
  o.duration = duration;
  o.profile = Profile::kHandheld;
  o.motion = MotionKind::kHandheld;
  o.events = false;
  o.imu_noise_free = true;
  return o;
}

// The row y of a rolling-shutter frame is the global-shutter render at that
// row's time, exactly (camera and moving agents alike); during a turn the
// frame as a whole is not the global-shutter one at its middle row's time.
TEST(HandheldRollingShutter, EachRowIsTheGlobalShutterRenderAtItsTime) {
  SimOptions o = handheldRun(3, 12.0);
  o.level = DynamicLevel::kHigh;
  SequenceGenerator gen(o);
  const HandheldSettings& h = *gen.handheld();
  ASSERT_FALSE(h.walk.turns.empty());
  const LookAround& turn = h.walk.turns.front();
  const double t = turn.start + 0.5 * turn.turn;  // fastest yaw
  const int height = gen.camera()->height();
  const double line_delay = h.readout / height;
  Renderer renderer(gen.camera(), gen.layout().body_T_cam);
  RenderOutput rolling, global;
  renderer.renderRollingShutter(gen.scene(), gen.trajectory(), t, line_delay, &rolling, 2);
  for (int y : {0, 1, 77, height / 2, 200, height - 1}) {
    const double t_row = renderer.rowTime(t, line_delay, y);
    EXPECT_NEAR(t_row, t + (y - 0.5 * height) * h.readout / height, 1e-15);
    renderer.render(gen.scene(), gen.trajectory().at(t_row), &global, 1);
    EXPECT_EQ(cv::norm(rolling.intensity.row(y), global.intensity.row(y), cv::NORM_INF), 0.0) << "row " << y;
    EXPECT_EQ(cv::norm(rolling.depth.row(y), global.depth.row(y), cv::NORM_INF), 0.0) << "row " << y;
    EXPECT_EQ(cv::norm(rolling.object.row(y), global.object.row(y), cv::NORM_INF), 0.0) << "row " << y;
  }
  renderer.render(gen.scene(), gen.trajectory().at(t), &global, 2);
  const double top = cv::norm(rolling.intensity.rowRange(0, 10), global.intensity.rowRange(0, 10), cv::NORM_L1) /
                     (10.0 * rolling.intensity.cols);
  const double middle = cv::norm(rolling.intensity.row(height / 2), global.intensity.row(height / 2), cv::NORM_L1);
  std::printf("readout %.1f ms at %.0f deg/s: top rows differ from the global shutter by %.3f on average\n",
              1e3 * h.readout, turn.peakRate() * 180.0 / M_PI, top);
  EXPECT_GT(top, 0.02);
  EXPECT_EQ(middle, 0.0);
}

struct TimedSink : SequenceSink {
  std::vector<FrameTime> timed;
  std::vector<double> frame_times;  // what the default forwarding hands to onFrame
  std::vector<ImuSample> imu;
  std::vector<BodyState> truth;
  void onImu(const ImuSample& s, const BodyState& b, const Eigen::Vector3d&, const Eigen::Vector3d&) override {
    imu.push_back(s);
    truth.push_back(b);
  }
  void onTimedFrame(const FrameTime& time, const cv::Mat& image, const cv::Mat& mask,
                    const RenderOutput& rendered) override {
    timed.push_back(time);
    SequenceSink::onTimedFrame(time, image, mask, rendered);
  }
  void onFrame(double t, const cv::Mat&, const cv::Mat&, const RenderOutput&) override { frame_times.push_back(t); }
  void onEvents(double, const std::vector<Event>&) override {}
};

// The generator delivers the clock's schedule: every frame but the dropped
// ones, with its stamp, and the true time to sinks that take onFrame; the
// IMU at the irregular instants, exact when noise-free.
TEST(HandheldSequence, DeliversTheClocksScheduleAndAnExactIrregularImu) {
  const SimOptions o = handheldRun(5, 8.0);
  SequenceGenerator gen(o);
  TimedSink sink;
  const SequenceStats stats = gen.run(&sink);
  const HandheldSettings& h = *gen.handheld();
  const std::vector<FrameTime> schedule = frameTimes(h.clock, gen.layout().frame_rate, o.duration, 0.5 * h.readout);
  std::vector<FrameTime> kept;
  for (const FrameTime& f : schedule) {
    if (!f.dropped) kept.push_back(f);
  }
  ASSERT_EQ(sink.timed.size(), kept.size());
  ASSERT_LT(kept.size(), schedule.size()) << "seed 5 drops a frame in 8 s";
  EXPECT_EQ(stats.frames_dropped, schedule.size() - kept.size());
  for (size_t k = 0; k < kept.size(); ++k) {
    EXPECT_EQ(sink.timed[k].index, kept[k].index);
    EXPECT_EQ(sink.timed[k].stamp, kept[k].stamp);
    EXPECT_EQ(sink.frame_times[k], kept[k].t);
  }
  const std::vector<double> imu_times = imuTimes(h.clock, o.imu.rate, o.duration);
  ASSERT_EQ(sink.imu.size(), imu_times.size());
  for (size_t k = 0; k < sink.imu.size(); ++k) {
    ASSERT_EQ(sink.imu[k].t, imu_times[k]);
    const BodyState s = gen.trajectory().at(imu_times[k]);
    EXPECT_LT((sink.imu[k].acc - ImuSynthesizer::specificForce(s, o.imu.g_norm)).norm(), 1e-12);
    EXPECT_LT((sink.imu[k].gyr - s.omega).norm(), 1e-12);
  }
  EXPECT_NEAR(stats.imu_dt_max - stats.imu_dt_min, 0.01 * h.clock.imu_jitter, 0.001 * h.clock.imu_jitter);
}

// With --imu-noise-free off, the white noise per sample follows the
// interval before it: n / sqrt(dt).
TEST(HandheldSequence, ImuWhiteNoiseFollowsTheIrregularIntervals) {
  ImuNoise noise;
  noise.acc_bias0_sigma = noise.gyr_bias0_sigma = noise.acc_w = noise.gyr_w = 0.0;
  ImuSynthesizer imu(noise, 5, false);
  BodyState still;
  double short_sum = 0.0, long_sum = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    short_sum += (imu.measure(still, 0.004).gyr - still.omega).squaredNorm();
    long_sum += (imu.measure(still, 0.006).gyr - still.omega).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(short_sum / (3 * n)), noise.gyr_n / std::sqrt(0.004), 0.02 * noise.gyr_n / std::sqrt(0.004));
  EXPECT_NEAR(std::sqrt(long_sum / (3 * n)), noise.gyr_n / std::sqrt(0.006), 0.02 * noise.gyr_n / std::sqrt(0.006));
}

TEST(HandheldExposure, BlurSamplesFollowTheMotion) {
  Exposure e;
  e.time = 0.01;
  EXPECT_EQ(e.sampleOffsets(0.8).size(), 1u);  // below a pixel: one render
  for (double px : {1.2, 1.7, 3.2, 5.5, 40.0}) {
    const std::vector<double> o = e.sampleOffsets(px);
    ASSERT_EQ(o.size() % 2, 1u);
    EXPECT_GE(o.size(), std::min<size_t>(Exposure::kMaxBlurSamples, static_cast<size_t>(0.5 * px) + 2));
    if (o.size() < static_cast<size_t>(Exposure::kMaxBlurSamples)) {
      EXPECT_LE(px / (o.size() - 1), 2.0 + 1e-9) << px << " px";  // renders at most 2 px apart
    }
    EXPECT_LE(o.size(), static_cast<size_t>(Exposure::kMaxBlurSamples));
    EXPECT_NEAR(o.front(), -0.005, 1e-15);
    EXPECT_NEAR(o.back(), 0.005, 1e-15);
    EXPECT_EQ(o[o.size() / 2], 0.0);
  }
  BodyState turning;
  turning.omega = Eigen::Vector3d(0.0, 0.0, 2.0);
  EXPECT_NEAR(blurPixels(turning, 0.01, 262.0), 5.24, 1e-9);
  e.time = 0.0;
  EXPECT_EQ(e.sampleOffsets(10.0).size(), 1u);
}

TEST(HandheldExposure, GainStepsAreContinuousAndInRange) {
  for (uint64_t seed = 0; seed < 30; ++seed) {
    const Exposure e = drawExposure(seed, 60.0);
    EXPECT_GE(e.time, 0.002);
    EXPECT_LE(e.time, 0.012);
    ASSERT_GE(e.steps.size(), 6u);
    EXPECT_EQ(e.gain(e.steps.front().t - 1e-9), 1.0);
    for (const GainStep& step : e.steps) {
      EXPECT_NEAR(e.gain(step.t), step.from, 1e-12);
      EXPECT_NEAR(e.gain(step.t + step.ramp), step.to, 1e-12);
      EXPECT_NEAR(e.gain(step.t + 0.5 * step.ramp), 0.5 * (step.from + step.to), 1e-12);
      EXPECT_GE(step.to, 0.6 - 1e-12);
      EXPECT_LE(step.to, 1.5 + 1e-12);
    }
  }
}

struct RenderSink : SequenceSink {
  std::vector<double> times;
  std::vector<cv::Mat> renders;
  void onImu(const ImuSample&, const BodyState&, const Eigen::Vector3d&, const Eigen::Vector3d&) override {}
  void onFrame(double t, const cv::Mat&, const cv::Mat&, const RenderOutput& rendered) override {
    times.push_back(t);
    renders.push_back(rendered.intensity.clone());
  }
  void onEvents(double, const std::vector<Event>&) override {}
};

// A blurred frame is the average of global-shutter renders over its
// exposure, times the gain; during a look-around it is not the sharp one.
TEST(HandheldExposure, FramesAverageTheirExposureTimesTheGain) {
  SimOptions o = handheldRun(3, 8.0);
  o.handheld.readout = 0.0;
  o.handheld.exposure_time = 0.01;
  SequenceGenerator gen(o);
  const HandheldSettings& h = *gen.handheld();
  ASSERT_FALSE(h.exposure.steps.empty());
  RenderSink sink;
  gen.run(&sink);
  const LookAround& turn = h.walk.turns.front();
  Renderer renderer(gen.camera(), gen.layout().body_T_cam);
  int checked = 0, gained = 0;
  for (size_t k = 0; k < sink.times.size(); ++k) {
    const double t = sink.times[k];
    const bool turning = t > turn.start + 0.3 * turn.turn && t < turn.start + 0.7 * turn.turn;
    if (k % 20 != 0 && !turning) continue;
    cv::Mat sum = cv::Mat::zeros(sink.renders[k].size(), CV_32FC1), middle;
    RenderOutput r;
    const std::vector<double> offsets = h.exposure.sampleOffsets(
        blurPixels(gen.trajectory().at(t), h.exposure.time, gen.layout().camera.fx));
    if (turning) {
      EXPECT_GE(offsets.size(), 3u);
    }
    for (double offset : offsets) {
      renderer.render(gen.scene(), gen.trajectory().at(t + offset), &r, 1);
      sum += r.intensity;
      if (offset == 0.0) middle = r.intensity.clone();
    }
    const cv::Mat expected = sum / static_cast<double>(offsets.size()) * h.exposure.gain(t);
    EXPECT_LT(cv::norm(sink.renders[k], expected, cv::NORM_INF), 1e-5) << "t = " << t;
    if (turning) {  // the yaw smears the image horizontally: less horizontal gradient than the sharp render
      auto gradient = [](const cv::Mat& m) {
        return cv::norm(m.colRange(1, m.cols), m.colRange(0, m.cols - 1), cv::NORM_L1);
      };
      EXPECT_LT(gradient(sink.renders[k]), 0.95 * gradient(middle * h.exposure.gain(t))) << "t = " << t;
    }
    gained += h.exposure.gain(t) != 1.0;
    ++checked;
  }
  EXPECT_GE(checked, 6);
  EXPECT_GE(gained, 1);
}

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The number after "key": in meta.json's text (the first occurrence).
double jsonNumber(const std::string& text, const std::string& key) {
  const size_t at = text.find("\"" + key + "\": ");
  if (at == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + at + key.size() + 4, nullptr);
}

bool parse(std::vector<const char*> args, SimOptions* o, std::string* error) {
  std::vector<const char*> argv = {"e2vins_sim", "--layout", "ecmd", "--level", "none", "--seed", "7",
                                   "--duration", "3", "--out", "/tmp/x"};
  argv.insert(argv.end(), args.begin(), args.end());
  bool help = false;
  return parseSimOptions(static_cast<int>(argv.size()), argv.data(), o, &help, error);
}

// What a user would write: the IMU noise off by the factor in its
// convention, td to be estimated, the readout if known; the truth in meta.json.
TEST(HandheldOutputs, ConfigStatesWhatAUserKnowsAndMetaTheTruth) {
  for (const bool known : {true, false}) {
    SimOptions o;
    std::string error;
    std::vector<const char*> args = {"--profile", "handheld", "--imu-noise-factor", "0.1", "--imu-noise-convention",
                                     "per_sample", "--no-events"};
    if (!known) args.push_back("--rolling-shutter-unknown");
    ASSERT_TRUE(parse(args, &o, &error)) << error;
    const std::string dir = (std::filesystem::temp_directory_path() / "e2vins_sim_handheld_cfg").string();
    o.out_dir = dir;
    SequenceGenerator gen(o);
    OutputFiles files(dir, o.start_time);
    files.close();
    writeConfigFiles(dir, gen);
    SequenceStats stats;
    writeMetaJson(dir, gen, stats);
    const Config c = loadConfig(dir + "/config/e2vins.yaml");
    const HandheldSettings& h = *gen.handheld();
    EXPECT_EQ(c.imu_noise_convention, ImuNoiseConvention::kPerSample);
    EXPECT_NEAR(c.acc_n, 0.1 * o.imu.acc_n * std::sqrt(2.0 * o.imu.rate), 1e-9);
    EXPECT_NEAR(c.gyr_w, 0.1 * o.imu.gyr_w * std::sqrt(o.imu.rate), 1e-12);
    EXPECT_TRUE(c.estimate_td);
    EXPECT_EQ(c.td, 0.0);
    EXPECT_TRUE(c.unknown_keys.empty()) << c.unknown_keys.front();
    const std::string yaml = readFile(dir + "/config/e2vins.yaml");
    EXPECT_EQ(yaml.find("rolling_shutter: 1") != std::string::npos, known);
    EXPECT_EQ(yaml.find("rolling_shutter_tr:") != std::string::npos, known);

    const std::string meta = readFile(dir + "/meta.json");
    EXPECT_NE(meta.find("\"profile\": \"handheld\""), std::string::npos);
    EXPECT_NEAR(jsonNumber(meta, "td"), h.clock.td, 1e-9);
    EXPECT_GT(std::abs(h.clock.td), 0.0);
    EXPECT_NEAR(jsonNumber(meta, "factor"), 0.1, 1e-12);
    EXPECT_NEAR(jsonNumber(meta, "readout"), h.readout, 1e-9);
    EXPECT_GE(h.readout, 0.010);
    EXPECT_LE(h.readout, 0.030);
    EXPECT_NEAR(jsonNumber(meta, "speed"), h.walk.speed, 1e-9);
    EXPECT_NE(meta.find(known ? "\"in_config\": true" : "\"in_config\": false"), std::string::npos);
    std::filesystem::remove_all(dir);
  }
}

TEST(HandheldOptions, ForcingOnePartLeavesTheOthersAsDrawn) {
  SimOptions drawn, forced, ideal, exact;
  std::string error;
  ASSERT_TRUE(parse({"--profile", "handheld"}, &drawn, &error)) << error;
  ASSERT_TRUE(parse({"--profile", "handheld", "--td", "-0.025", "--imu-noise-factor", "7", "--readout", "0"}, &forced,
                    &error))
      << error;
  ASSERT_TRUE(parse({"--profile", "handheld", "--ideal-timing"}, &ideal, &error)) << error;
  ASSERT_TRUE(parse({"--profile", "handheld", "--imu-noise-exact"}, &exact, &error)) << error;
  EXPECT_EQ(drawn.motion, MotionKind::kHandheld);
  const HandheldSettings a = drawHandheldSettings(7, 3.0, drawn.handheld);
  const HandheldSettings b = drawHandheldSettings(7, 3.0, forced.handheld);
  const HandheldSettings i = drawHandheldSettings(7, 3.0, ideal.handheld);
  const HandheldSettings e = drawHandheldSettings(7, 3.0, exact.handheld);
  EXPECT_EQ(b.clock.td, -0.025);
  EXPECT_EQ(b.imu_statement.factor, 7.0);
  EXPECT_EQ(b.imu_statement.convention, a.imu_statement.convention);
  EXPECT_EQ(b.readout, 0.0);
  EXPECT_EQ(b.walk.speed, a.walk.speed);
  EXPECT_EQ(b.clock.stamp_jitter, a.clock.stamp_jitter);
  EXPECT_EQ(b.clock.drop_rate, a.clock.drop_rate);
  EXPECT_TRUE(i.clock.ideal());
  EXPECT_EQ(i.readout, a.readout);
  EXPECT_EQ(e.imu_statement.factor, 1.0);
  EXPECT_EQ(e.imu_statement.convention, ImuNoiseConvention::kContinuous);
  EXPECT_EQ(e.clock.td, a.clock.td);
}

TEST(HandheldOptions, RejectsWhatDoesNotApplyWithOneLineNamingIt) {
  struct Case {
    std::vector<const char*> args;
    const char* names;
  };
  const std::vector<Case> cases = {
      {{"--profile", "bike"}, "--profile"},
      {{"--td", "0.01"}, "--td"},
      {{"--readout", "0.01"}, "--readout"},
      {{"--imu-noise-exact"}, "--imu-noise-exact"},
      {{"--rolling-shutter-unknown"}, "--rolling-shutter-unknown"},
      {{"--profile", "handheld", "--td", "0.9"}, "--td"},
      {{"--profile", "handheld", "--imu-noise-factor", "0"}, "--imu-noise-factor"},
      {{"--profile", "handheld", "--imu-noise-convention", "kalibr"}, "--imu-noise-convention"},
      {{"--profile", "handheld", "--readout", "0.5"}, "--readout"},
      {{"--profile", "handheld", "--imu-noise-exact", "--imu-noise-factor", "2"}, "--imu-noise-exact"},
      {{"--profile", "handheld", "--motion", "street"}, "--motion"},
      {{"--profile", "handheld", "--scenario", "junction_stop"}, "junction_stop"},
      {{"--exposure", "0.01"}, "--exposure"},
      {{"--profile", "handheld", "--exposure", "0.2"}, "--exposure"},
  };
  for (const Case& c : cases) {
    SimOptions o;
    std::string error;
    EXPECT_FALSE(parse(c.args, &o, &error)) << c.names;
    EXPECT_NE(error.find(c.names), std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace sim
}  // namespace e2vins
