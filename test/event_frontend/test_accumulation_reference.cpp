// The optimized MotionCompensator against the pre-issue-25 loop
// (reference_accumulation.h): count, time sum and landed events must match
// bit for bit, with and without translation, with a per-pixel depth map and
// with events at the borders and out of time order.
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "e2vins/event_frontend/gyro_history.h"
#include "e2vins/event_frontend/motion_compensation.h"
#include "reference_accumulation.h"
#include "synthetic_events.h"
#include "test_cameras.h"

namespace e2vins {
namespace {

bool sameBits(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

struct Scene {
  std::vector<Event> events;
  std::vector<CameraMotionBin> bins;
  double t0 = 0.0, t1 = 0.0;
};

Scene makeScene(const PinholeCamera& cam, bool translate) {
  const Eigen::Matrix4d body_T_cam = test::viodeBodyTCam();
  test::SceneSpec spec;
  spec.body_rate = Eigen::Vector3d(1.5, -2.0, 0.8);  // fast: many votes leave the image
  spec.events_per_pixel = 2.0;
  spec.noise_rate = 2e5;
  const auto dots = test::randomDots(1500, -20, -20, cam.width() + 20, cam.height() + 20, Eigen::Vector2d::Zero(), 3);
  Scene scene;
  scene.events = test::renderEvents(cam, body_T_cam.topLeftCorner<3, 3>(), spec, dots, 4);
  // Events on the border rows and columns, past the sensor and out of order.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  scene.t0 = spec.t_end - spec.window;
  scene.t1 = spec.t_end;
  for (int i = 0; i < 2000; ++i) {
    Event e;
    e.t = scene.t0 + spec.window * uni(rng);
    e.x = static_cast<uint16_t>(i % 3 == 0 ? cam.width() - 1 - i % 2 : (i % 3 == 1 ? i % 2 : uni(rng) * cam.width()));
    e.y = static_cast<uint16_t>(i % 5 == 0 ? cam.height() - 1 : (i % 5 == 1 ? 0 : uni(rng) * (cam.height() + 3)));
    scene.events.insert(scene.events.begin() + static_cast<std::ptrdiff_t>(uni(rng) * scene.events.size()), e);
  }
  GyroHistory gyro;
  for (const ImuSample& s : test::gyroSamples(spec, 0.9, 200.0, Eigen::Vector3d::Zero())) gyro.add(s);
  std::vector<Eigen::Matrix3d> R;
  EXPECT_TRUE(gyro.rotationsToEnd(scene.t0, scene.t1, 60, Eigen::Vector3d::Zero(), &R));
  const Eigen::Vector3d velocity(0.5, -0.3, 6.0);
  scene.bins = cameraMotionBins(R, body_T_cam, translate ? &velocity : nullptr, scene.t0, scene.t1);
  return scene;
}

void expectSameAsReference(const std::shared_ptr<PinholeCamera>& cam, bool translate, bool depth_map) {
  const Scene scene = makeScene(*cam, translate);
  cv::Mat inverse_depth;
  if (depth_map) {
    inverse_depth.create(cam->height(), cam->width(), CV_32F);
    cv::randu(inverse_depth, 0.05, 1.0);
  }
  const EventSpan span{scene.events.data(), scene.events.size()};
  const MotionCompensator compensator(cam);
  const test::ReferenceAccumulator reference(*cam);
  cv::Mat count, tsum, ref_count, ref_tsum;
  const size_t landed =
      compensator.accumulate(span, scene.t0, scene.t1, scene.bins, inverse_depth, 0.2f, &count, &tsum);
  const size_t ref_landed =
      reference.accumulate(span, scene.t0, scene.t1, scene.bins, inverse_depth, 0.2f, &ref_count, &ref_tsum);
  EXPECT_GT(landed, scene.events.size() / 2);
  EXPECT_LT(landed, scene.events.size());  // some leave the image
  EXPECT_EQ(landed, ref_landed);
  EXPECT_TRUE(sameBits(count, ref_count));
  EXPECT_TRUE(sameBits(tsum, ref_tsum));
}

TEST(AccumulationReference, DistortedRotationOnlyMatchesBitForBit) {
  expectSameAsReference(test::makePinhole({346, 260, 255.0, 254.0, 172.0, 131.0, -0.25, 0.08, 1e-3, -5e-4}), false,
                        false);
}

TEST(AccumulationReference, DistortedWithTranslationMatchesBitForBit) {
  expectSameAsReference(test::makePinhole({346, 260, 255.0, 254.0, 172.0, 131.0, -0.25, 0.08, 1e-3, -5e-4}), true,
                        false);
}

TEST(AccumulationReference, PerPixelDepthMatchesBitForBit) {
  expectSameAsReference(test::makePinhole({752, 480, 376.0, 376.0, 376.0, 240.0, 0.0, 0.0, 0.0, 0.0}), true, true);
}

TEST(AccumulationReference, NoBinsMatchesBitForBit) {
  const auto cam = test::makePinhole({346, 260, 255.0, 254.0, 172.0, 131.0, -0.25, 0.08, 1e-3, -5e-4});
  const Scene scene = makeScene(*cam, false);
  const EventSpan span{scene.events.data(), scene.events.size()};
  cv::Mat count, tsum, ref_count, ref_tsum;
  const size_t landed = MotionCompensator(cam).accumulate(span, scene.t0, scene.t1, {}, cv::Mat(), 0.0f, &count, &tsum);
  const size_t ref_landed =
      test::ReferenceAccumulator(*cam).accumulate(span, scene.t0, scene.t1, {}, cv::Mat(), 0.0f, &ref_count, &ref_tsum);
  EXPECT_EQ(landed, ref_landed);
  EXPECT_TRUE(sameBits(count, ref_count));
  EXPECT_TRUE(sameBits(tsum, ref_tsum));
}

}  // namespace
}  // namespace e2vins
