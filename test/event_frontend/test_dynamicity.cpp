#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "e2vins/event_frontend/dynamicity_map.h"
#include "e2vins/event_frontend/event_frontend.h"
#include "rendered_scene.h"

namespace e2vins {
namespace {

// Mann-Whitney ROC AUC of a map against a mask (ties count half).
double rocAuc(const cv::Mat& score, const cv::Mat& mask) {
  std::vector<std::pair<float, bool>> v;
  for (int y = 0; y < score.rows; ++y)
    for (int x = 0; x < score.cols; ++x)
      v.emplace_back(score.at<float>(y, x), mask.at<uint8_t>(y, x) != 0);
  std::sort(v.begin(), v.end());
  double rank_sum = 0, n_pos = 0;
  for (size_t i = 0; i < v.size();) {
    size_t j = i;
    while (j < v.size() && v[j].first == v[i].first) ++j;
    const double rank = 0.5 * (i + 1 + j);
    for (size_t k = i; k < j; ++k)
      if (v[k].second) {
        rank_sum += rank;
        ++n_pos;
      }
    i = j;
  }
  const double n_neg = v.size() - n_pos;
  return (rank_sum - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg);
}

// Fraction of pixels that carry events outside the mask with D below 0.2.
double backgroundBelow(const EventFrontendResult& r, const cv::Mat& mask, float level) {
  int with_events = 0, low = 0;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      if (mask.at<uint8_t>(y, x) || r.count.at<float>(y, x) < 0.5f) continue;
      ++with_events;
      if (r.dynamicity.at<float>(y, x) < level) ++low;
    }
  return with_events ? static_cast<double>(low) / with_events : 1.0;
}

EventFrontendResult runFrontend(const test::RenderedScene& scene) {
  EventFrontend frontend(test::davisCamera(), test::viodeBodyTCam(), 0.03, 0.7);
  for (const ImuSample& s : scene.imu) frontend.addImu(s);
  frontend.addEvents(scene.events);
  return frontend.process(scene.t_end);
}

class MovingPatch : public ::testing::TestWithParam<unsigned> {};

// A textured rectangle moving on its own in front of a textured background
// seen by a rotating camera (events from the ESIM-like synthesizer).
TEST_P(MovingPatch, StandsOutAgainstTheRotatingBackground) {
  test::RenderSpec spec;
  spec.seed = GetParam();
  const test::RenderedScene scene = test::renderScene(*test::davisCamera(), test::viodeBodyTCam(), spec);
  const EventFrontendResult r = runFrontend(scene);
  ASSERT_TRUE(r.enough_events);
  ASSERT_TRUE(r.rotation_compensated);
  const cv::Mat& D = r.dynamicity;
  double min_v, max_v;
  cv::minMaxLoc(D, &min_v, &max_v);
  EXPECT_GE(min_v, 0.0);
  EXPECT_LE(max_v, 1.0);
  const double patch_mean = cv::mean(D, scene.mask)[0];
  const double bg_low = backgroundBelow(r, scene.mask, 0.2f);
  const double auc = rocAuc(D, scene.mask);
  std::printf("seed %u: %zu events, patch mean D %.3f, background with events below 0.2: %.1f %%, AUC %.3f\n",
              spec.seed, r.events_in_window, patch_mean, 100.0 * bg_low, auc);
  EXPECT_GT(patch_mean, 0.5);
  EXPECT_GT(bg_low, 0.85);
  EXPECT_GT(auc, 0.9);
}
INSTANTIATE_TEST_SUITE_P(Seeds, MovingPatch, ::testing::Values(1u, 2u));

TEST(Dynamicity, SignedMeanTimeAloneWouldMissTheTexturedInterior) {
  // Documents why the metric pools squared deviations: the signed paper
  // metric marks only the recent half of each smeared edge.
  test::RenderSpec spec;
  const test::RenderedScene scene = test::renderScene(*test::davisCamera(), test::viodeBodyTCam(), spec);
  const EventFrontendResult r = runFrontend(scene);
  cv::Mat signed_rho = r.mean_time - 0.5;
  cv::Mat has_events = r.count > 0.5f;
  signed_rho.setTo(0.0f, ~has_events);
  const double auc_signed = rocAuc(signed_rho, scene.mask);
  const double auc = rocAuc(r.dynamicity, scene.mask);
  std::printf("AUC signed mean time %.3f, chi-square metric %.3f\n", auc_signed, auc);
  EXPECT_GT(auc, auc_signed + 0.1);
}

TEST(Dynamicity, StaticRenderedSceneHasFewFalsePositives) {
  test::RenderSpec spec;
  spec.moving_patch = false;
  spec.body_rate *= 2.0;
  const test::RenderedScene scene = test::renderScene(*test::davisCamera(), test::viodeBodyTCam(), spec);
  const EventFrontendResult r = runFrontend(scene);
  ASSERT_TRUE(r.enough_events);
  // Content that entered the view during the window only has recent events
  // and rightly looks new: judge the part seen over the whole window.
  const cv::Mat inner = r.dynamicity(cv::Rect(20, 20, 346 - 40, 260 - 40));
  const double above = cv::countNonZero(inner > 0.5f) / static_cast<double>(inner.total());
  const double all = cv::countNonZero(r.dynamicity > 0.5f) / static_cast<double>(r.dynamicity.total());
  std::printf("static scene: %.2f %% of inner pixels with D > 0.5 (%.2f %% of all)\n",
              100.0 * above, 100.0 * all);
  // D = 1/2 sits at a few times the frame's own evidence floor, so the most
  // textured static corners reach it: a few percent, not a blanket.
  EXPECT_LT(above, 0.06);
}

TEST(Dynamicity, StaticSceneHasLowDynamicityAndNoEventsMeansZero) {
  cv::Mat count = cv::Mat::zeros(50, 60, CV_32F), tsum = cv::Mat::zeros(50, 60, CV_32F);
  cv::Mat T, D;
  computeDynamicity(count, tsum, DynamicityParams(), &T, &D);
  EXPECT_EQ(cv::countNonZero(D), 0);
  // Sharp static points: many events per pixel, spread over the window.
  for (int y = 5; y < 45; y += 6)
    for (int x = 5; x < 55; x += 6) {
      count.at<float>(y, x) = 20.0f;
      tsum.at<float>(y, x) = 10.0f;
    }
  const double reference = computeDynamicity(count, tsum, DynamicityParams(), &T, &D);
  EXPECT_NEAR(reference, 0.5, 1e-6);
  EXPECT_NEAR(T.at<float>(5, 5), 0.5f, 1e-6);
  double max_d;
  cv::minMaxLoc(D, nullptr, &max_d);
  EXPECT_LT(max_d, 0.2);
}

}  // namespace
}  // namespace e2vins
