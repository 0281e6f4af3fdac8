#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "test_cameras.h"
#include "e2vins/event_frontend/event_frontend.h"
#include "e2vins/event_frontend/motion_compensation.h"
#include "synthetic_events.h"

namespace e2vins {
namespace {

double variance(const cv::Mat& m) {
  cv::Scalar mean, stddev;
  cv::meanStdDev(m, mean, stddev);
  return stddev[0] * stddev[0];
}

// Weighted centroid of all votes: where a single event landed.
Eigen::Vector2d centroid(const cv::Mat& count) {
  double sx = 0, sy = 0, s = 0;
  for (int y = 0; y < count.rows; ++y)
    for (int x = 0; x < count.cols; ++x) {
      const double c = count.at<float>(y, x);
      sx += c * x;
      sy += c * y;
      s += c;
    }
  return Eigen::Vector2d(sx / s, sy / s);
}

// A model the compensator does not know: exercises the generic path.
class WrappedCamera : public CameraModel {
 public:
  explicit WrappedCamera(std::shared_ptr<const CameraModel> inner)
      : CameraModel(inner->width(), inner->height()), inner_(std::move(inner)) {}
  std::string typeName() const override { return "WRAPPED"; }
  Eigen::Vector3d lift(const Eigen::Vector2d& p) const override { return inner_->lift(p); }
  bool project(const Eigen::Vector3d& X, Eigen::Vector2d* p) const override {
    return inner_->project(X, p);
  }
  bool projectWithJacobian(const Eigen::Vector3d& X, Eigen::Vector2d* p,
                           Eigen::Matrix<double, 2, 3>* J) const override {
    return inner_->projectWithJacobian(X, p, J);
  }
  double focalLength() const override { return inner_->focalLength(); }

 private:
  std::shared_ptr<const CameraModel> inner_;
};

std::shared_ptr<const CameraModel> fisheyeCamera() {
  return test::makeFisheye({346, 260, -0.01, 0.002, -0.0005, 0.0001, 200, 199, 173, 129});
}

class SingleEventWarp : public ::testing::TestWithParam<int> {};

// One event warped with a known camera motion lands where the camera model
// says: checks the inline projections against CameraModel::project.
TEST_P(SingleEventWarp, LandsWhereTheModelProjects) {
  std::shared_ptr<const CameraModel> cam;
  if (GetParam() == 0) cam = test::davisCamera();
  if (GetParam() == 1) cam = fisheyeCamera();
  if (GetParam() == 2) cam = std::make_shared<WrappedCamera>(test::davisCamera());
  MotionCompensator mc(cam);
  CameraMotionBin bin;
  bin.R = test::expSO3(Eigen::Vector3d(0.01, -0.02, 0.015)).cast<float>();
  bin.c = Eigen::Vector3f(0.02f, -0.01f, 0.05f);
  const float inverse_depth = 0.25f;
  for (const auto& px : {Eigen::Vector2i(40, 30), Eigen::Vector2i(173, 130), Eigen::Vector2i(300, 220)}) {
    Event e;
    e.t = 0.99;
    e.x = static_cast<uint16_t>(px.x());
    e.y = static_cast<uint16_t>(px.y());
    std::vector<Event> one{e};
    cv::Mat count, tsum;
    ASSERT_EQ(mc.accumulate(EventSpan{one.data(), 1}, 0.97, 1.0, {bin}, cv::Mat(), inverse_depth,
                            &count, &tsum), 1u);
    const Eigen::Vector3d f = cam->lift(px.cast<double>());
    Eigen::Vector2d expected;
    ASSERT_TRUE(cam->project(bin.R.cast<double>() * f + inverse_depth * bin.c.cast<double>(), &expected));
    EXPECT_LT((centroid(count) - expected).norm(), 2e-3) << cam->typeName() << " " << px.transpose();
    EXPECT_NEAR(cv::sum(count)[0], 1.0, 1e-5);
    EXPECT_NEAR(cv::sum(tsum)[0], 2.0 / 3.0, 1e-5);  // (0.99 - 0.97) / 0.03
  }
}
INSTANTIATE_TEST_SUITE_P(Models, SingleEventWarp, ::testing::Values(0, 1, 2));

TEST(MotionCompensation, StaticSceneUnderRotationBecomesSharp) {
  const auto cam = test::davisCamera();
  const Eigen::Matrix4d body_T_cam = test::viodeBodyTCam();
  test::SceneSpec spec;
  spec.t_end = 1.0;
  spec.noise_rate = 2e4;
  // A brisk rotation (2.3 rad/s, ~17 px of blur over the window): rounding
  // events to integer pixels limits how sharp the compensated image can be.
  spec.body_rate = Eigen::Vector3d(0.9, -2.0, 0.6);
  spec.events_per_pixel = 2.0;
  const Eigen::Vector3d bias(0.02, -0.01, 0.015);
  const auto dots = test::randomDots(800, 0, 0, 346, 260, Eigen::Vector2d::Zero(), 3);
  const auto events = test::renderEvents(*cam, body_T_cam.topLeftCorner<3, 3>(), spec, dots, 4);
  ASSERT_GT(events.size(), 5000u);

  EventFrontend frontend(cam, body_T_cam, spec.window, 0.7);
  for (const ImuSample& s : test::gyroSamples(spec, 0.9, 200.0, bias)) frontend.addImu(s);
  frontend.setGyroBias(bias);
  frontend.addEvents(events);
  const EventFrontendResult r = frontend.process(spec.t_end);
  ASSERT_TRUE(r.rotation_compensated);
  ASSERT_TRUE(r.enough_events);
  EXPECT_EQ(r.events_in_window, events.size());

  MotionCompensator raw(cam);
  cv::Mat raw_count, raw_tsum;
  raw.accumulate(EventSpan{events.data(), events.size()}, spec.t_end - spec.window, spec.t_end, {},
                 cv::Mat(), 0.0f, &raw_count, &raw_tsum);
  const double sharp = variance(r.count), blurred = variance(raw_count);
  std::printf("count variance: compensated %.3f, uncompensated %.3f, ratio %.1f\n", sharp, blurred,
              sharp / blurred);
  EXPECT_GE(sharp, 3.0 * blurred);

  // Without the bias correction the gain is smaller but compensation still helps.
  EventFrontend biased(cam, body_T_cam, spec.window, 0.7);
  for (const ImuSample& s : test::gyroSamples(spec, 0.9, 200.0, bias)) biased.addImu(s);
  biased.addEvents(events);
  const double sharp_biased = variance(biased.process(spec.t_end).count);
  EXPECT_GT(sharp, sharp_biased);
}

TEST(MotionCompensation, OnlyFullyCompensatedMapsMayVeto) {
  auto result = [](bool imu, bool hint, bool compensate_translation) {
    EventFrontendParams params;
    params.compensate_translation = compensate_translation;
    EventFrontend fe(test::davisCamera(), Eigen::Matrix4d::Identity(), 0.03, 0.7, params);
    if (imu)
      for (double t = 0.9; t < 1.05; t += 0.005) {
        ImuSample s;
        s.t = t;
        fe.addImu(s);
      }
    if (hint) fe.setMotionHint(Eigen::Vector3d(0, 0, 5), 10.0);
    return fe.process(1.0);
  };
  EXPECT_TRUE(result(true, true, true).fully_compensated);
  EXPECT_FALSE(result(true, false, true).fully_compensated);   // before the estimator's first velocity
  EXPECT_TRUE(result(true, false, false).fully_compensated);   // rotation only, by configuration
  EXPECT_FALSE(result(false, true, true).fully_compensated);   // no gyro over the window
}

TEST(MotionCompensation, TranslationHintSharpensANearPlaneSeenWhileDriving) {
  // Camera looking forward (z) driving at 10 m/s towards a fronto-parallel
  // plane 3 m away: pure translation, rotation compensation cannot help.
  const auto cam = test::davisCamera();
  const Eigen::Matrix4d body_T_cam = Eigen::Matrix4d::Identity();
  const double depth = 3.0, speed = 10.0, window = 0.03, t_end = 2.0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<Event> events;
  std::vector<cv::Point> truth;  // where each point is at t_end
  for (int i = 0; i < 800; ++i) {
    const Eigen::Vector2d px(20 + uni(rng) * 306, 20 + uni(rng) * 220);
    truth.emplace_back(static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y())));
    const Eigen::Vector3d P = cam->lift(px) * depth;
    for (int k = 0; k < 20; ++k) {
      const double t = t_end - window * uni(rng);
      const Eigen::Vector3d Pt = P + Eigen::Vector3d(0, 0, speed * (t_end - t));  // farther earlier
      Eigen::Vector2d q;
      if (!cam->project(Pt, &q) || q.x() < 0 || q.y() < 0 || q.x() > 345 || q.y() > 259) continue;
      Event e;
      e.t = t;
      e.x = static_cast<uint16_t>(std::lround(q.x()));
      e.y = static_cast<uint16_t>(std::lround(q.y()));
      events.push_back(e);
    }
  }
  std::sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  // Share of the votes within 1 px of the points' positions at t_end.
  cv::Mat near = cv::Mat::zeros(260, 346, CV_8U);
  for (const cv::Point& p : truth) cv::rectangle(near, p - cv::Point(1, 1), p + cv::Point(1, 1), 255, -1);
  auto concentration = [&](bool hint) {
    EventFrontend fe(cam, body_T_cam, window, 0.7);
    for (double t = 1.9; t < 2.05; t += 0.005) {
      ImuSample s;
      s.t = t;
      fe.addImu(s);
    }
    if (hint) fe.setMotionHint(Eigen::Vector3d(0, 0, speed), depth);
    fe.addEvents(events);
    const EventFrontendResult r = fe.process(t_end);
    EXPECT_EQ(r.translation_compensated, hint);
    EXPECT_EQ(r.fully_compensated, hint);
    cv::Mat inside;
    r.count.copyTo(inside, near);
    return cv::sum(inside)[0] / cv::sum(r.count)[0];
  };
  const double with = concentration(true), without = concentration(false);
  std::printf("forward motion: votes within 1 px of the truth: with hint %.3f, without %.3f\n", with,
              without);
  EXPECT_GT(with, 0.9);
  EXPECT_GT(with, without + 0.2);
}

}  // namespace
}  // namespace e2vins
