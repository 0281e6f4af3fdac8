// Whole-sequence checks on short runs: motion compensation with the true
// rotation sharpens the events, masks follow the level, output is
// deterministic whatever the thread count.
#include <gtest/gtest.h>

#include <cmath>

#include <filesystem>

#include "e2vins/common/config.h"
#include "e2vins/sim/outputs.h"
#include "e2vins/sim/sequence.h"

namespace e2vins {
namespace sim {
namespace {

struct MemorySink : SequenceSink {
  std::vector<ImuSample> imu;
  std::vector<double> frame_times;
  std::vector<cv::Mat> frames, masks;
  std::vector<Event> events;
  std::vector<double> packet_ends;
  void onImu(const ImuSample& s, const BodyState&, const Eigen::Vector3d&, const Eigen::Vector3d&) override {
    imu.push_back(s);
  }
  void onFrame(double t, const cv::Mat& image, const cv::Mat& mask, const RenderOutput&) override {
    frame_times.push_back(t);
    frames.push_back(image.clone());
    masks.push_back(mask.clone());
  }
  void onEvents(double t_end, const std::vector<Event>& packet) override {
    for (const Event& e : packet) {
      EXPECT_LE(e.t, t_end + 1e-12);
      EXPECT_GT(e.t, t_end - SequenceGenerator::kPacketLength - 1e-12);
    }
    events.insert(events.end(), packet.begin(), packet.end());
    packet_ends.push_back(t_end);
  }
};

SimOptions shortRun(DynamicLevel level, MotionKind motion, double duration, bool events) {
  SimOptions o;
  o.layout = LayoutKind::kEcmd;
  o.level = level;
  o.seed = 4;
  o.duration = duration;
  o.motion = motion;
  o.events = events;
  o.imu_noise_free = true;
  o.events_config.seed = 9;
  return o;
}

double variance(const cv::Mat& m) {
  cv::Scalar mean, sd;
  cv::meanStdDev(m, mean, sd);
  return sd[0] * sd[0];
}

TEST(SimSequence, RotationOnlyEventsLineUpWhenCompensatedWithTrueRotation) {
  SequenceGenerator gen(shortRun(DynamicLevel::kNone, MotionKind::kRotation, 1.0, true));
  MemorySink sink;
  const SequenceStats stats = gen.run(&sink);
  ASSERT_GT(stats.events, 10000u);
  for (size_t i = 1; i < sink.events.size(); ++i) ASSERT_LE(sink.events[i - 1].t, sink.events[i].t);

  // Reference time: the frame with the fastest rotation after warm-up.
  double t_ref = 0.0, best_rate = 0.0;
  for (double t : sink.frame_times) {
    const double rate = gen.trajectory().at(t).omega.norm();
    if (t >= 0.2 && rate > best_rate) {
      best_rate = rate;
      t_ref = t;
    }
  }
  ASSERT_GT(best_rate, 0.2);
  const CameraModel& cam = *gen.camera();
  const Eigen::Matrix3d r_bc = gen.layout().body_T_cam.linear();
  const Eigen::Matrix3d r_wc_ref = gen.trajectory().at(t_ref).q.toRotationMatrix() * r_bc;
  // Count images of the window before t_ref, raw and warped to t_ref.
  // scale != 1 warps with a wrongly scaled rotation (as if the gyro were off).
  auto countImages = [&](double window, cv::Mat* raw, cv::Mat* comp, double scale = 1.0) {
    *raw = cv::Mat::zeros(cam.height(), cam.width(), CV_32FC1);
    *comp = raw->clone();
    size_t used = 0;
    for (const Event& e : sink.events) {
      if (e.t <= t_ref - window || e.t > t_ref) continue;
      ++used;
      raw->at<float>(e.y, e.x) += 1.0f;
      const Eigen::Matrix3d r_wc = gen.trajectory().at(e.t).q.toRotationMatrix() * r_bc;
      const Eigen::AngleAxisd rel(r_wc_ref.transpose() * r_wc);
      const Eigen::Vector3d f = Eigen::AngleAxisd(rel.angle() * scale, rel.axis()) * cam.lift(Eigen::Vector2d(e.x, e.y));
      Eigen::Vector2d px;
      if (!cam.project(f, &px)) continue;
      const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
      if (x >= 0 && y >= 0 && x < cam.width() && y < cam.height()) comp->at<float>(y, x) += 1.0f;
    }
    return used;
  };
  double ratio_short = 0.0;
  for (double window : {0.03, 0.1}) {
    cv::Mat raw, comp;
    const size_t used = countImages(window, &raw, &comp);
    ASSERT_GT(used, 5000u);
    const double ratio = variance(comp) / variance(raw);
    std::printf("window %.2f s: compensated / raw count-image variance %.2f (%zu events, %.2f rad/s)\n", window,
                ratio, used, best_rate);
    if (window < 0.05) {
      ratio_short = ratio;
      EXPECT_GE(ratio, 1.5);  // ~6 px of rotation blur removed
    } else {
      EXPECT_GE(ratio, 3.0);  // ~20 px of blur removed
      EXPECT_GT(ratio, ratio_short);  // the longer the blur, the more it gains
      for (double scale : {0.8, 1.2}) {  // the true rotation is the sharpest
        cv::Mat raw_s, comp_s;
        countImages(window, &raw_s, &comp_s, scale);
        std::printf("  with the rotation scaled by %.1f: %.2f\n", scale, variance(comp_s) / variance(raw));
        EXPECT_LT(variance(comp_s), 0.9 * variance(comp));
      }
    }
  }
}

TEST(SimSequence, MasksAreEmptyWithoutObjectsAndNotWithMany) {
  {
    SequenceGenerator gen(shortRun(DynamicLevel::kNone, MotionKind::kStreet, 1.0, false));
    EXPECT_TRUE(gen.scene().agents.empty());
    MemorySink sink;
    const SequenceStats stats = gen.run(&sink);
    ASSERT_EQ(sink.masks.size(), 21u);
    for (const cv::Mat& m : sink.masks) EXPECT_EQ(cv::countNonZero(m), 0);
    EXPECT_EQ(stats.max_mask_fraction, 0.0);
    EXPECT_TRUE(sink.events.empty());
  }
  {
    SequenceGenerator gen(shortRun(DynamicLevel::kHigh, MotionKind::kStreet, 2.0, false));
    MemorySink sink;
    const SequenceStats stats = gen.run(&sink);
    std::printf("high level: %.1f %% of pixels moving on average, %.1f %% at most\n",
                100.0 * stats.mean_mask_fraction, 100.0 * stats.max_mask_fraction);
    EXPECT_GT(stats.mean_mask_fraction, 0.05);
    for (const cv::Mat& m : sink.masks) {
      double lo, hi;
      cv::minMaxLoc(m, &lo, &hi);
      EXPECT_TRUE(hi == 0.0 || hi == 255.0);
    }
  }
}

TEST(SimSequence, FramesImuAndEventsHaveTheLayoutRates) {
  SequenceGenerator gen(shortRun(DynamicLevel::kLow, MotionKind::kStreet, 0.5, true));
  MemorySink sink;
  gen.run(&sink);
  EXPECT_EQ(sink.frames.size(), 11u);
  EXPECT_EQ(sink.imu.size(), 101u);
  EXPECT_EQ(sink.frames[0].type(), CV_8UC3);
  EXPECT_EQ(sink.frames[0].cols, 346);
  EXPECT_EQ(sink.frames[0].rows, 260);
  EXPECT_NEAR(sink.packet_ends.size(), 50, 1);
  for (size_t i = 1; i < sink.packet_ends.size(); ++i) {
    EXPECT_NEAR(sink.packet_ends[i] - sink.packet_ends[i - 1], SequenceGenerator::kPacketLength, 1e-9);
  }
}

TEST(SimSequence, SameSeedSameOutputWhateverTheThreads) {
  auto run = [](int threads) {
    SimOptions o = shortRun(DynamicLevel::kHigh, MotionKind::kStreet, 0.3, true);
    o.imu_noise_free = false;
    o.threads = threads;
    SequenceGenerator gen(o);
    MemorySink sink;
    gen.run(&sink);
    return sink;
  };
  const MemorySink a = run(1), b = run(2);
  ASSERT_EQ(a.events.size(), b.events.size());
  ASSERT_GT(a.events.size(), 1000u);
  for (size_t i = 0; i < a.events.size(); ++i) {
    ASSERT_EQ(a.events[i].t, b.events[i].t);
    ASSERT_EQ(a.events[i].x, b.events[i].x);
    ASSERT_EQ(a.events[i].y, b.events[i].y);
    ASSERT_EQ(a.events[i].polarity, b.events[i].polarity);
  }
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_EQ(cv::norm(a.frames[i], b.frames[i], cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.masks[i], b.masks[i], cv::NORM_INF), 0.0);
  }
  ASSERT_EQ(a.imu.size(), b.imu.size());
  for (size_t i = 0; i < a.imu.size(); ++i) EXPECT_EQ((a.imu[i].acc - b.imu[i].acc).norm(), 0.0);
}

TEST(SimSequence, WrittenConfigLoadsWithTheTrueCalibration) {
  for (LayoutKind layout : {LayoutKind::kEcmd, LayoutKind::kViode}) {
    SimOptions o = shortRun(DynamicLevel::kLow, MotionKind::kStreet, 0.1, true);
    o.layout = layout;
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("e2vins_sim_cfg_" + std::string(toString(layout)))).string();
    SequenceGenerator gen(o);
    OutputFiles files(dir, o.start_time);
    files.close();
    writeConfigFiles(dir, gen);
    const Config c = loadConfig(dir + "/config/e2vins.yaml");
    EXPECT_EQ(c.imu_topic, gen.layout().imu_topic);
    EXPECT_EQ(c.image0_topic, gen.layout().image_topic);
    EXPECT_EQ(c.event_topic, gen.layout().event_topic);
    EXPECT_EQ(c.image_width, gen.layout().camera.width);
    EXPECT_NEAR(c.acc_n, o.imu.acc_n, 1e-12);
    ASSERT_EQ(c.cameras.size(), 1u);
    EXPECT_LT((c.cameras[0].body_T_cam - gen.layout().body_T_cam.matrix()).norm(), 1e-9);
    const Eigen::Vector2d px(100.5, 77.25);
    EXPECT_LT((c.cameras[0].model->lift(px) - gen.camera()->lift(px)).norm(), 1e-9);
    EXPECT_TRUE(c.unknown_keys.empty()) << c.unknown_keys.front();
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
}  // namespace sim
}  // namespace e2vins
