// The refinements of the dynamicity map beyond the per-pixel metric: the
// spatial evidence density, its calibration, the running average over
// frames, and the ego-motion displacement map.
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "test_cameras.h"
#include "e2vins/common/camera_model.h"
#include "e2vins/event_frontend/dynamicity_map.h"
#include "e2vins/event_frontend/ego_displacement.h"
#include "e2vins/event_frontend/event_frontend.h"

namespace e2vins {
namespace {

std::shared_ptr<const CameraModel> idealCamera() { return test::makePinhole({}); }

// A pixel whose events all came late in the window (smeared motion) among
// pixels whose events are spread over it (sharp static structure).
void addPixel(cv::Mat* count, cv::Mat* tsum, int x, int y, float c, float mean_time) {
  count->at<float>(y, x) = c;
  tsum->at<float>(y, x) = c * mean_time;
}

TEST(DynamicitySupport, ClusteredEvidenceOutweighsTheSameEvidenceScattered) {
  const int w = 346, h = 260;
  cv::Mat count = cv::Mat::zeros(h, w, CV_32F), tsum = cv::Mat::zeros(h, w, CV_32F);
  for (int y = 3; y < h; y += 5)
    for (int x = 3; x < w; x += 5) addPixel(&count, &tsum, x, y, 4.0f, 0.5f);
  // 48 late pixels in a 8x6 block around (60, 60), centre pixel left empty...
  for (int y = 57; y < 63; ++y)
    for (int x = 56; x < 64; ++x) addPixel(&count, &tsum, x, y, 4.0f, 0.95f);
  addPixel(&count, &tsum, 60, 60, 0.0f, 0.0f);
  // ...and 48 late pixels scattered over the right half, far apart.
  std::vector<cv::Point> scattered;
  for (int i = 0; i < 48; ++i) {
    const cv::Point p(190 + (i % 8) * 20, 20 + (i / 8) * 40);
    scattered.push_back(p);
    addPixel(&count, &tsum, p.x, p.y, 4.0f, 0.95f);
  }
  cv::Mat T, B, D;
  computeEvidenceDensity(count, tsum, DynamicityParams(), &T, &B);
  computeDynamicity(count, tsum, DynamicityParams(), &T, &D);
  double min_d, max_d;
  cv::minMaxLoc(D, &min_d, &max_d);
  EXPECT_GE(min_d, 0.0);
  EXPECT_LE(max_d, 1.0);
  // Step 2 is where clustering counts: compare densities, before the
  // calibration saturates both.
  float scattered_max = 0.0f;
  for (const cv::Point& p : scattered) scattered_max = std::max(scattered_max, B.at<float>(p));
  const float cluster_centre = B.at<float>(60, 60);  // no events of its own
  std::printf("density: cluster centre %.5f, scattered max %.5f; D cluster %.3f, static %.3f\n",
              cluster_centre, scattered_max, D.at<float>(60, 60), D.at<float>(200, 60));
  EXPECT_GT(cluster_centre, 2.0f * scattered_max);
  EXPECT_GT(D.at<float>(60, 60), 0.6);
  EXPECT_LT(D.at<float>(200, 60), 0.1);
}

TEST(DynamicitySupport, CalibrationIsMonotoneFromZeroToOne) {
  DynamicityParams params;
  cv::Mat density(1, 5, CV_32F), D;
  params.floor_ratio = 0.0;  // a floor-free map: half = min_density_half
  const float half = static_cast<float>(params.min_density_half);
  const float values[5] = {0.0f, 0.5f * half, half, 2.0f * half, 10.0f};
  for (int i = 0; i < 5; ++i) density.at<float>(0, i) = values[i];
  densityToDynamicity(density, params, &D);
  EXPECT_FLOAT_EQ(D.at<float>(0, 0), 0.0f);
  EXPECT_NEAR(D.at<float>(0, 2), 0.5, 1e-6);
  // Symmetric in log B around the half point.
  EXPECT_NEAR(D.at<float>(0, 1) + D.at<float>(0, 3), 1.0, 1e-6);
  EXPECT_LT(D.at<float>(0, 1), 0.2f);
  for (int i = 1; i < 5; ++i) EXPECT_GT(D.at<float>(0, i), D.at<float>(0, i - 1) - 1e-7f);
  EXPECT_LE(D.at<float>(0, 4), 1.0f);
}

// Static texture only: a floor with a textured quarter eight floors up.
cv::Mat texturedDensity() {
  cv::Mat density(120, 160, CV_32F, cv::Scalar(1e-3f));
  density(cv::Rect(0, 0, 80, 60)).setTo(8e-3f);
  return density;
}

double shareAbove(const cv::Mat& D, float level) {
  return cv::countNonZero(D > level) / static_cast<double>(D.total());
}

TEST(DynamicitySupport, FrameWithoutAMoverIsGatedOff) {
  DynamicityParams ungated;
  ungated.mover_gate_ratio = 0.0;
  cv::Mat D_ungated, D;
  densityToDynamicity(texturedDensity(), ungated, &D_ungated);
  densityToDynamicity(texturedDensity(), DynamicityParams(), &D);
  // Floor-relative calibration alone marks the textured quarter ...
  EXPECT_GT(shareAbove(D_ungated, 0.5f), 0.2);
  // ... the gate sees no mover (the top stays 8 floors up) and clears it.
  double max_d;
  cv::minMaxLoc(D, nullptr, &max_d);
  EXPECT_LT(max_d, 0.05);
}

TEST(DynamicitySupport, FrameWithAMoverKeepsItsMap) {
  cv::Mat density = texturedDensity();
  density(cv::Rect(110, 70, 24, 24)).setTo(0.1f);  // a mover 100 floors up on 3 % of the image
  DynamicityParams ungated;
  ungated.mover_gate_ratio = 0.0;
  cv::Mat D_ungated, D;
  densityToDynamicity(density, ungated, &D_ungated);
  densityToDynamicity(density, DynamicityParams(), &D);
  EXPECT_GT(D.at<float>(80, 120), 0.99f);
  EXPECT_NEAR(moverGate(1e-3, 0.1, DynamicityParams()), 1.0, 1e-6);
  EXPECT_LT(cv::norm(D, D_ungated, cv::NORM_INF), 1e-5);
}

TEST(DynamicitySupport, GateIsHalfAtItsRatioAndMonotone) {
  const DynamicityParams params;
  EXPECT_NEAR(moverGate(1.0, params.mover_gate_ratio, params), 0.5, 1e-12);
  double previous = 0.0;
  for (double top = 1.0; top < 100.0; top *= 1.5) {
    const double g = moverGate(1.0, top, params);
    EXPECT_GE(g, previous);
    previous = g;
  }
  EXPECT_EQ(moverGate(1.0, 0.0, params), 0.0);  // no evidence anywhere
  EXPECT_EQ(moverGate(0.0, 1.0, params), 1.0);  // evidence on less than the floor's share of the image
}

// Events of one window ending at t_end: background events at random pixels
// and times, plus (optionally) a block whose pixels fire late in the window.
std::vector<Event> windowEvents(double t_end, bool with_block, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> ux(0, 345), uy(0, 259);
  std::uniform_real_distribution<double> s(0.0, 1.0);
  const double window = 0.03;
  std::vector<Event> events;
  for (int i = 0; i < 3000; ++i) {
    Event e;
    e.t = t_end - window + window * s(rng);
    e.x = static_cast<uint16_t>(ux(rng));
    e.y = static_cast<uint16_t>(uy(rng));
    events.push_back(e);
  }
  if (with_block)
    for (int y = 100; y < 130; ++y)
      for (int x = 150; x < 180; ++x)
        for (int k = 0; k < 4; ++k) {
          Event e;
          e.t = t_end - window * (0.02 + 0.08 * s(rng));
          e.x = static_cast<uint16_t>(x);
          e.y = static_cast<uint16_t>(y);
          events.push_back(e);
        }
  std::sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  return events;
}

// D at the block's centre in the frame after the block has gone.
float dynamicityAfterTheBlockLeft(double smoothing, double second_frame_time) {
  EventFrontendParams params;
  params.temporal_smoothing = smoothing;
  // The block carries more events than the sparse background, so the frame
  // statistics of the gate are not those of a street scene; the gate has
  // tests of its own.
  params.dynamicity.mover_gate_ratio = 0.0;
  EventFrontend frontend(idealCamera(), Eigen::Matrix4d::Identity(), 0.03, 0.7, params);
  frontend.addEvents(windowEvents(1.0, true, 1));
  const EventFrontendResult first = frontend.process(1.0);
  EXPECT_TRUE(first.enough_events);
  EXPECT_GT(first.dynamicity.at<float>(115, 165), 0.8f);
  frontend.addEvents(windowEvents(second_frame_time, false, 2));
  const EventFrontendResult second = frontend.process(second_frame_time);
  EXPECT_TRUE(second.enough_events);
  return second.dynamicity.at<float>(115, 165);
}

TEST(DynamicitySupport, RunningAverageRemembersRecentFramesOnly) {
  const float without = dynamicityAfterTheBlockLeft(0.0, 1.05);
  const float with = dynamicityAfterTheBlockLeft(0.6, 1.05);
  const float after_gap = dynamicityAfterTheBlockLeft(0.6, 2.0);
  std::printf("D where the block was: no average %.3f, average %.3f, after a 1 s gap %.3f\n", without, with,
              after_gap);
  EXPECT_LT(without, 0.2f);
  EXPECT_GT(with, without + 0.3f);
  EXPECT_LT(with, 1.0f);
  EXPECT_NEAR(after_gap, without, 0.05f);
}

TEST(EgoDisplacement, MatchesThePinholeFlowOfATranslation) {
  const auto camera = idealCamera();
  EXPECT_TRUE(egoDisplacement(*camera, {}, cv::Mat(), 0.1f).empty());
  // Sideways: camera centre 0.1 m to the side at the window start, points
  // 10 m away: every static point moves fx * 0.1 / 10 = 2.5 px.
  std::vector<CameraMotionBin> bins(4);
  bins[0].c = Eigen::Vector3f(0.1f, 0.0f, 0.0f);
  const cv::Mat sideways = egoDisplacement(*camera, bins, cv::Mat(), 0.1f);
  ASSERT_EQ(sideways.size(), cv::Size(346, 260));
  EXPECT_NEAR(sideways.at<float>(130, 173), 2.5f, 1e-3f);
  EXPECT_NEAR(sideways.at<float>(20, 20), 2.5f, 1e-3f);
  // Forward by 0.5 m towards points 10 m away: expansion from the principal
  // point, |x_n| fx (1 / (1 - 0.05) - 1) px.
  bins[0].c = Eigen::Vector3f(0.0f, 0.0f, -0.5f);
  const cv::Mat forward = egoDisplacement(*camera, bins, cv::Mat(), 0.1f);
  EXPECT_LT(forward.at<float>(130, 173), 0.3f);
  const double u = 4 * 8 + 4, v = 130;  // a cell centre on the principal row
  EXPECT_NEAR(forward.at<float>(static_cast<int>(v), static_cast<int>(u)), std::abs(u - 173.0) * (1.0 / 0.95 - 1.0),
              0.05);
  // A per-pixel inverse depth map is used where given.
  cv::Mat inverse_depth(260, 346, CV_32F, cv::Scalar(0.1f));
  inverse_depth(cv::Rect(0, 0, 173, 260)).setTo(0.2f);
  bins[0].c = Eigen::Vector3f(0.1f, 0.0f, 0.0f);
  const cv::Mat mixed = egoDisplacement(*camera, bins, inverse_depth, 0.0f);
  EXPECT_NEAR(mixed.at<float>(100, 20), 5.0f, 1e-3f);
  EXPECT_NEAR(mixed.at<float>(100, 330), 2.5f, 1e-3f);
}

}  // namespace
}  // namespace e2vins
