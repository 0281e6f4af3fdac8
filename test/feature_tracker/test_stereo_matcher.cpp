#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "e2vins/feature_tracker/feature_tracker.h"
#include "e2vins/feature_tracker/stereo_matcher.h"
#include "stereo_test_util.h"

namespace e2vins {
namespace {

using test::makeStereoConfig;
using test::Scene;
using test::StereoRig;

constexpr double kDepth = 3.0;  // m, the fronto-parallel plane
constexpr double kWindowRadius = 11.0;  // px, the matcher's 21x21 KLT window

// cam0 features of the left image, each with its own dynamicity.
FeatureFrame leftFeatures(const Config& config, const cv::Mat& left) {
  FeatureTracker tracker(config, 0);
  FeatureFrame frame = tracker.track(0.0, left);
  for (size_t i = 0; i < frame.features.size(); ++i) frame.features[i].dynamicity = (i % 10) / 10.0;
  return frame;
}

bool windowInside(double u, double v, const StereoRig& rig) {
  return u >= kWindowRadius && v >= kWindowRadius && u < rig.width - kWindowRadius &&
         v < rig.height - kWindowRadius;
}

std::map<int64_t, FeatureObservation> byId(const std::vector<FeatureObservation>& features) {
  std::map<int64_t, FeatureObservation> out;
  for (const FeatureObservation& f : features) out[f.id] = f;
  return out;
}

TEST(StereoMatcher, ConstantDisparityIsRecovered) {
  const StereoRig rig;
  const Config config = makeStereoConfig(rig);
  const Scene scene(rig.width, rig.height, 11);
  const double shift = rig.rightViewShift(kDepth);  // -12.53 + 5 px
  const cv::Mat left = scene.view(0, 0), right = scene.view(shift, 0);
  const FeatureFrame frame = leftFeatures(config, left);
  ASSERT_EQ(frame.features.size(), 150u);

  const StereoMatcher matcher(config);
  StereoMatchStats stats;
  const std::vector<FeatureObservation> matches = matcher.match(left, right, frame, &stats);
  EXPECT_EQ(stats.candidates, 150u);
  EXPECT_EQ(stats.matched, matches.size());
  EXPECT_GE(matches.size(), 135u);

  const auto left_by_id = byId(frame.features);
  std::set<int64_t> ids;
  size_t checked = 0;
  const CameraModel& right_model = *config.cameras[1].model;
  for (const FeatureObservation& r : matches) {
    EXPECT_EQ(r.camera, 1);
    EXPECT_TRUE(ids.insert(r.id).second) << "id " << r.id << " matched twice";
    const auto it = left_by_id.find(r.id);
    ASSERT_NE(it, left_by_id.end()) << "id " << r.id << " is not a cam0 feature";
    const FeatureObservation& l = it->second;
    EXPECT_EQ(r.vx, 0.0);
    EXPECT_EQ(r.vy, 0.0);
    EXPECT_EQ(r.dynamicity, l.dynamicity);
    // The normalized point is the cam1 model's undistortion of the pixel...
    const Eigen::Vector2d xy = right_model.undistort(Eigen::Vector2d(r.u, r.v));
    EXPECT_NEAR(r.x, xy.x(), 1e-9);
    EXPECT_NEAR(r.y, xy.y(), 1e-9);
    if (!windowInside(l.u, l.v, rig) || !windowInside(l.u + shift, l.v, rig)) continue;
    ++checked;
    // ...and lands where the geometry puts it: u_right = u_left - d (+ the
    // principal point offset), x_right = x_left - b / Z.
    EXPECT_NEAR(r.u, l.u + shift, 0.1) << "id " << r.id;
    EXPECT_NEAR(r.v, l.v, 0.1) << "id " << r.id;
    EXPECT_NEAR(r.x, l.x - rig.baseline / kDepth, 0.1 / rig.focal) << "id " << r.id;
    EXPECT_NEAR(r.y, l.y, 0.1 / rig.focal) << "id " << r.id;
  }
  EXPECT_GE(checked, 120u);
}

TEST(StereoMatcher, RelativePoseComesFromTheExtrinsics) {
  const StereoRig rig;
  const StereoMatcher matcher(makeStereoConfig(rig));
  EXPECT_TRUE(matcher.rotationCam1FromCam0().isIdentity(1e-12));
  // cam1 sits at +b on cam0's x axis, so a cam0 point is at x - b in cam1.
  EXPECT_TRUE(matcher.translationCam1FromCam0().isApprox(Eigen::Vector3d(-rig.baseline, 0, 0), 1e-12));
  EXPECT_TRUE(matcher.hasBaseline());
}

// The right half of the right image shows nothing (occluded, blank): what
// cam0 sees there cannot be matched; what stays visible still is.
TEST(StereoMatcher, OccludedFeaturesAreRejected) {
  const StereoRig rig;
  const Config config = makeStereoConfig(rig);
  const Scene scene(rig.width, rig.height, 12);
  const double shift = rig.rightViewShift(kDepth);
  const cv::Mat left = scene.view(0, 0);
  cv::Mat right = scene.view(shift, 0);
  const int blank_from = rig.width / 2;
  right(cv::Rect(blank_from, 0, rig.width - blank_from, rig.height)).setTo(128);
  const FeatureFrame frame = leftFeatures(config, left);

  StereoMatchStats stats;
  const auto matches = byId(StereoMatcher(config).match(left, right, frame, &stats));
  size_t hidden = 0, visible = 0, visible_matched = 0;
  for (const FeatureObservation& l : frame.features) {
    const double expected_u = l.u + shift;
    const auto it = matches.find(l.id);
    if (expected_u > blank_from + kWindowRadius) {
      ++hidden;
      EXPECT_EQ(it, matches.end()) << "id " << l.id << " matched at " << it->second.u << " inside the blank part";
    } else if (expected_u < blank_from - kWindowRadius && windowInside(l.u, l.v, rig) &&
               windowInside(expected_u, l.v, rig)) {
      ++visible;
      if (it == matches.end()) continue;
      ++visible_matched;
      EXPECT_NEAR(it->second.u, expected_u, 0.1) << "id " << l.id;
    }
  }
  EXPECT_GE(hidden, 40u);
  EXPECT_GE(visible, 40u);
  EXPECT_GE(visible_matched, visible * 9 / 10);
  EXPECT_GT(stats.not_round_trip + stats.lost + stats.dissimilar, 0u);
  std::printf("  hidden %zu, visible %zu (matched %zu); lost %zu, round trip %zu, dissimilar %zu, epipolar %zu, "
              "behind %zu\n", hidden, visible, visible_matched, stats.lost, stats.not_round_trip, stats.dissimilar,
              stats.off_epipolar, stats.behind_camera);
}

// Something else in front of the plane in cam1's right half (textured, so
// KLT converges somewhere): the round trip gives the wrong matches away.
TEST(StereoMatcher, FeaturesHiddenByOtherContentAreRejected) {
  const StereoRig rig;
  const Config config = makeStereoConfig(rig);
  const Scene scene(rig.width, rig.height, 17), occluder(rig.width, rig.height, 99);
  const double shift = rig.rightViewShift(kDepth);
  const cv::Mat left = scene.view(0, 0);
  cv::Mat right = scene.view(shift, 0);
  const int hidden_from = rig.width / 2;
  const cv::Rect hidden_part(hidden_from, 0, rig.width - hidden_from, rig.height);
  occluder.view(0, 0)(hidden_part).copyTo(right(hidden_part));
  const FeatureFrame frame = leftFeatures(config, left);

  StereoMatchStats stats;
  const auto matches = byId(StereoMatcher(config).match(left, right, frame, &stats));
  size_t hidden = 0;
  for (const FeatureObservation& l : frame.features) {
    if (l.u + shift <= hidden_from + kWindowRadius) continue;
    ++hidden;
    const auto it = matches.find(l.id);
    EXPECT_EQ(it, matches.end()) << "id " << l.id << " matched at " << it->second.u << " on the occluder";
  }
  EXPECT_GE(hidden, 40u);
  std::printf("  hidden %zu; lost %zu, round trip %zu, dissimilar %zu, epipolar %zu, behind %zu, matched %zu\n",
              hidden, stats.lost, stats.not_round_trip, stats.dissimilar, stats.off_epipolar, stats.behind_camera,
              stats.matched);
}

// The backward check follows flow_back like the tracker's does.
TEST(StereoMatcher, FlowBackSettingIsHonoured) {
  const StereoRig rig;
  Config config = makeStereoConfig(rig);
  const Scene scene(rig.width, rig.height, 12);
  const cv::Mat left = scene.view(0, 0);
  cv::Mat right = scene.view(rig.rightViewShift(kDepth), 0);
  right(cv::Rect(rig.width / 2, 0, rig.width - rig.width / 2, rig.height)).setTo(128);
  const FeatureFrame frame = leftFeatures(config, left);

  StereoMatchStats with_check;
  StereoMatcher(config).match(left, right, frame, &with_check);
  EXPECT_GT(with_check.not_round_trip, 0u);
  config.flow_back = false;
  StereoMatchStats without_check;
  StereoMatcher(config).match(left, right, frame, &without_check);
  EXPECT_EQ(without_check.not_round_trip, 0u);
  EXPECT_GE(without_check.matched, with_check.matched);
}

// A vertical shift has no place in a rig displaced along x: beyond the
// epipolar tolerance (2 px) every match goes, below it they stay.
TEST(StereoMatcher, VerticalShiftBeyondTheEpipolarToleranceIsRejected) {
  const StereoRig rig;
  const Config config = makeStereoConfig(rig);
  const Scene scene(rig.width, rig.height, 13);
  const cv::Mat left = scene.view(0, 0);
  const FeatureFrame frame = leftFeatures(config, left);
  const StereoMatcher matcher(config);
  const double shift = rig.rightViewShift(kDepth);

  StereoMatchStats far_off;
  EXPECT_TRUE(matcher.match(left, scene.view(shift, 6.0), frame, &far_off).empty());
  EXPECT_GE(far_off.off_epipolar, frame.features.size() * 8 / 10);

  StereoMatchStats near_line;
  const auto matches = matcher.match(left, scene.view(shift, 0.8), frame, &near_line);
  EXPECT_GE(matches.size(), frame.features.size() * 8 / 10);
  EXPECT_LE(near_line.off_epipolar, frame.features.size() / 20);
}

// Disparity of the wrong sign: the point would lie behind the cameras.
TEST(StereoMatcher, NegativeDisparityIsRejected) {
  const StereoRig rig;
  const Config config = makeStereoConfig(rig);
  const Scene scene(rig.width, rig.height, 14);
  const cv::Mat left = scene.view(0, 0);
  const FeatureFrame frame = leftFeatures(config, left);
  StereoMatchStats stats;
  const cv::Mat right = scene.view(rig.right_cx_offset + rig.disparity(kDepth), 0);
  EXPECT_TRUE(StereoMatcher(config).match(left, right, frame, &stats).empty());
  EXPECT_GE(stats.behind_camera, frame.features.size() * 8 / 10);
}

// Without a baseline (extrinsics not calibrated yet) there is no geometry
// to judge by: matches pass on KLT alone.
TEST(StereoMatcher, ZeroBaselineSkipsTheGeometricChecks) {
  StereoRig rig;
  rig.baseline = 0.0;
  const Config config = makeStereoConfig(rig);
  const StereoMatcher matcher(config);
  EXPECT_FALSE(matcher.hasBaseline());
  const Scene scene(rig.width, rig.height, 13);
  const cv::Mat left = scene.view(0, 0);
  const FeatureFrame frame = leftFeatures(config, left);
  EXPECT_GE(matcher.match(left, scene.view(-3.0, 6.0), frame).size(), frame.features.size() * 8 / 10);
}

TEST(StereoMatcher, OnlyCam0ObservationsAreMatched) {
  const StereoRig rig;
  const Config config = makeStereoConfig(rig);
  const Scene scene(rig.width, rig.height, 15);
  const cv::Mat left = scene.view(0, 0), right = scene.view(rig.rightViewShift(kDepth), 0);
  FeatureFrame frame = leftFeatures(config, left);
  const size_t cam0 = frame.features.size();
  FeatureObservation already_cam1 = frame.features.front();
  already_cam1.camera = 1;
  frame.features.push_back(already_cam1);
  StereoMatchStats stats;
  const auto matches = StereoMatcher(config).match(left, right, frame, &stats);
  EXPECT_EQ(stats.candidates, cam0);
  EXPECT_LE(matches.size(), cam0);
}

void expectOneLineError(const StereoMatcher& matcher, const cv::Mat& left, const cv::Mat& right,
                        const FeatureFrame& frame, const std::string& mentions) {
  try {
    matcher.match(left, right, frame);
    ADD_FAILURE() << "no exception for " << mentions;
  } catch (const TrackerInputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_NE(what.find(mentions), std::string::npos) << what;
  }
}

TEST(StereoMatcher, BadImagesThrowOneLine) {
  const StereoRig rig;
  const Config config = makeStereoConfig(rig);
  const StereoMatcher matcher(config);
  const Scene scene(rig.width, rig.height, 16);
  const cv::Mat left = scene.view(0, 0);
  const FeatureFrame frame = leftFeatures(config, left);
  expectOneLineError(matcher, left, cv::Mat(rig.height, 640, CV_8UC1, cv::Scalar(0)), frame, "640x480");
  expectOneLineError(matcher, left, cv::Mat(rig.height, rig.width, CV_8UC3, cv::Scalar(0)), frame, "CV_8UC1");
  const cv::Mat small(rig.height, 640, CV_8UC1, cv::Scalar(0));
  expectOneLineError(matcher, small, small, frame, "the config says 752x480");
}

TEST(StereoMatcher, MonoConfigIsRefused) {
  Config config = makeStereoConfig();
  config.num_of_cam = 1;
  config.cameras.resize(1);
  EXPECT_THROW(StereoMatcher{config}, std::invalid_argument);
  Config no_model = makeStereoConfig();
  no_model.cameras[1].model.reset();
  EXPECT_THROW(StereoMatcher{no_model}, std::invalid_argument);
}

}  // namespace
}  // namespace e2vins
