// Stereo through e2vins::Pipeline: cam0 and cam1 images paired by stamp,
// the cam1 matches added to the frames the estimator gets (FrameReport::
// features counts every observation handed over), and the pairing faults
// counted. No bag, no ROS.
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "e2vins/common/config.h"
#include "e2vins/system/pipeline.h"
#include "test_cameras.h"
#include "tracker_test_util.h"

namespace e2vins {
namespace {

constexpr double kBaseline = 0.1;   // m
constexpr double kDepth = 2.0;      // m
constexpr double kFocal = 250.0;
constexpr double kFrameStep = 0.05; // s
constexpr double kStart = 100.0;

Config stereoConfig() {
  Config config = loadConfig(std::string(E2VINS_SOURCE_DIR) + "/config/ecmd/ecmd_left_mono_imu.yaml");
  config.event_topic.clear();
  config.show_track = false;
  config.freq = 0.0;  // every frame goes to the estimator
  test::PinholeIntrinsics intrinsics;
  intrinsics.fx = intrinsics.fy = kFocal;
  config.cameras[0].model = test::makePinhole(intrinsics);
  CameraConfig right = config.cameras[0];
  right.body_T_cam(0, 3) += kBaseline;
  config.cameras.push_back(right);
  config.num_of_cam = 2;
  config.image1_topic = "/DAVIS346_right/image";
  validateConfig(config);
  return config;
}

Config monoConfig() {
  Config config = stereoConfig();
  config.cameras.resize(1);
  config.num_of_cam = 1;
  validateConfig(config);
  return config;
}

void feedStillImu(Pipeline* pipeline, double t0, double t1) {
  for (int i = 0; t0 + i * 0.005 < t1; ++i) {
    ImuSample s;
    s.t = t0 + i * 0.005;
    s.acc = Eigen::Vector3d(0, 0, 9.81);
    pipeline->addImu(s);
  }
}

uint64_t dropped(const PipelineStats& stats, const std::string& kind) {
  const auto it = stats.dropped.find(kind);
  return it == stats.dropped.end() ? 0 : it->second;
}

struct Sequence {
  Sequence() : scene(346, 260, 21) {}
  double t(int k) const { return kStart + kFrameStep * (k + 1); }
  cv::Mat left(int k) const { return scene.view(0.4 * k, 0.0); }
  cv::Mat right(int k) const { return scene.view(0.4 * k - kFocal * kBaseline / kDepth, 0.0); }
  test::Scene scene;
};

void collect(const std::vector<FrameReport>& reports, std::map<double, size_t>* features) {
  for (const FrameReport& r : reports) (*features)[r.t] = r.features;
}

constexpr int kFrames = 8;

std::map<double, size_t> monoFeatures(const Sequence& seq) {
  Pipeline mono(monoConfig(), nullptr);
  feedStillImu(&mono, kStart, kStart + 1.0);
  std::map<double, size_t> features;
  for (int k = 0; k < kFrames; ++k) collect(mono.addImage(seq.t(k), seq.left(k)), &features);
  collect(mono.finish(), &features);
  return features;
}

TEST(StereoPipeline, FramesWithBothImagesCarryCamera1Observations) {
  const Sequence seq;
  const std::map<double, size_t> mono = monoFeatures(seq);
  ASSERT_EQ(mono.size(), static_cast<size_t>(kFrames));

  Pipeline stereo(stereoConfig(), nullptr);
  feedStillImu(&stereo, kStart, kStart + 1.0);
  std::map<double, size_t> features;
  for (int k = 0; k < kFrames; ++k) {
    // Either stream may come first.
    if (k % 2 == 0) {
      collect(stereo.addImage(seq.t(k), seq.left(k)), &features);
      collect(stereo.addRightImage(seq.t(k), seq.right(k)), &features);
    } else {
      collect(stereo.addRightImage(seq.t(k) + 4e-4, seq.right(k)), &features);  // stamps 0.4 ms apart still pair
      collect(stereo.addImage(seq.t(k), seq.left(k)), &features);
    }
  }
  collect(stereo.finish(), &features);
  ASSERT_EQ(features.size(), mono.size());
  for (const auto& kv : mono) {
    const size_t cam0 = kv.second, all = features.at(kv.first);
    // The same cam0 tracks plus most of them again in cam1.
    EXPECT_GT(all, cam0 + cam0 * 8 / 10) << "t " << kv.first;
    EXPECT_LE(all, 2 * cam0) << "t " << kv.first;
  }
  const PipelineStats& stats = stereo.stats();
  EXPECT_EQ(stats.right_images, static_cast<uint64_t>(kFrames));
  EXPECT_EQ(stats.stereo_frames, static_cast<uint64_t>(kFrames));
  EXPECT_EQ(dropped(stats, "image0_without_image1_kept"), 0u);
  EXPECT_EQ(dropped(stats, "image1_without_image0"), 0u);
}

TEST(StereoPipeline, UnpairedImagesAreCounted) {
  const Sequence seq;
  const std::map<double, size_t> mono = monoFeatures(seq);
  constexpr int kNoRight = 3;
  Pipeline stereo(stereoConfig(), nullptr);
  feedStillImu(&stereo, kStart, kStart + 1.0);
  std::map<double, size_t> features;
  for (int k = 0; k < kFrames; ++k) {
    collect(stereo.addImage(seq.t(k), seq.left(k)), &features);
    if (k != kNoRight) collect(stereo.addRightImage(seq.t(k), seq.right(k)), &features);
    // A cam1 image half way between two frames has no cam0 image.
    if (k == 5) collect(stereo.addRightImage(seq.t(k) + 0.5 * kFrameStep, seq.right(k)), &features);
  }
  collect(stereo.addRightImage(seq.t(kFrames), seq.right(kFrames)), &features);  // after the last cam0 image
  collect(stereo.finish(), &features);
  ASSERT_EQ(features.size(), static_cast<size_t>(kFrames));
  // The frame without its cam1 image went on mono, the others did not.
  EXPECT_EQ(features.at(seq.t(kNoRight)), mono.at(seq.t(kNoRight)));
  EXPECT_GT(features.at(seq.t(kNoRight + 1)), mono.at(seq.t(kNoRight + 1)));
  const PipelineStats& stats = stereo.stats();
  EXPECT_EQ(dropped(stats, "image0_without_image1_kept"), 1u);
  EXPECT_EQ(dropped(stats, "image1_without_image0"), 2u);
  EXPECT_EQ(stats.stereo_frames, static_cast<uint64_t>(kFrames - 1));

  // A cam1 image of the wrong size is dropped by kind.
  stereo.addRightImage(seq.t(kFrames) + 1.0, cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)));
  EXPECT_EQ(dropped(stereo.stats(), "image1_wrong_size"), 1u);
}

TEST(StereoPipeline, RightImagesNeedAStereoConfig) {
  Pipeline mono(monoConfig(), nullptr);
  EXPECT_THROW(mono.addRightImage(1.0, cv::Mat(260, 346, CV_8UC1, cv::Scalar(0))), std::logic_error);
}

}  // namespace
}  // namespace e2vins
