// The stereo matcher on rendered simulator pairs: the cam1 points it returns
// agree with the true ones from the rendered depth, without a disparity bias
// (at 0.1 m baseline and 262 px focal length a 0.05 px bias would already
// move depths at 20 m by 4 %).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "e2vins/common/config.h"
#include "e2vins/feature_tracker/feature_tracker.h"
#include "e2vins/feature_tracker/grayscale.h"
#include "e2vins/feature_tracker/stereo_matcher.h"
#include "e2vins/sim/options.h"
#include "e2vins/sim/sequence.h"

namespace e2vins {
namespace sim {
namespace {

struct PairSink : SequenceSink {
  std::vector<double> times;
  std::vector<cv::Mat> left, right, left_depth;
  void onImu(const ImuSample&, const BodyState&, const Eigen::Vector3d&, const Eigen::Vector3d&) override {}
  void onFrame(double t, const cv::Mat& image, const cv::Mat&, const RenderOutput& rendered) override {
    times.push_back(t);
    left.push_back(image.clone());
    left_depth.push_back(rendered.depth.clone());
  }
  void onRightFrame(double, const cv::Mat& image, const RenderOutput&) override { right.push_back(image.clone()); }
  void onEvents(double, const std::vector<Event>&) override {}
};

Config stereoConfig(const SequenceGenerator& gen) {
  Config c;
  c.num_of_cam = 2;
  c.image_width = gen.camera()->width();
  c.image_height = gen.camera()->height();
  c.freq = 0;  // every frame published
  for (const Eigen::Isometry3d& T : {gen.layout().body_T_cam, gen.layout().body_T_cam1}) {
    CameraConfig cam;
    cam.model = gen.camera();
    cam.body_T_cam = T.matrix();
    c.cameras.push_back(cam);
  }
  return c;
}

// Bilinear depth at a subpixel, false near a depth edge or the sky.
bool depthAt(const cv::Mat& depth, double u, double v, double* z) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= depth.cols || v0 + 1 >= depth.rows) return false;
  const double ax = u - u0, ay = v - v0;
  const float d[4] = {depth.at<float>(v0, u0), depth.at<float>(v0, u0 + 1), depth.at<float>(v0 + 1, u0),
                      depth.at<float>(v0 + 1, u0 + 1)};
  *z = (1 - ay) * ((1 - ax) * d[0] + ax * d[1]) + ay * ((1 - ax) * d[2] + ax * d[3]);
  for (float x : d)
    if (!std::isfinite(x) || std::abs(x - *z) > 0.01 * *z) return false;
  return true;
}

void expectUnbiasedMatches(LayoutKind layout) {
  SimOptions o;
  o.layout = layout;
  o.level = DynamicLevel::kNone;
  o.seed = 1;
  o.duration = 1.5;
  o.events = false;
  o.threads = 2;
  o.stereo = true;
  SequenceGenerator gen(o);
  PairSink sink;
  gen.run(&sink);
  ASSERT_EQ(sink.left.size(), sink.right.size());
  const Config config = stereoConfig(gen);
  FeatureTracker tracker(config, 0);
  const StereoMatcher matcher(config);
  const double focal = gen.camera()->focalLength();
  std::vector<double> errors;  // px along x on cam1's normalized plane, matched - true
  size_t left_total = 0, matched_total = 0;
  for (size_t k = 0; k < sink.left.size(); ++k) {
    const cv::Mat left = toGrayscale("bgr8", sink.left[k]), right = toGrayscale("bgr8", sink.right[k]);
    const FeatureFrame frame = tracker.track(sink.times[k], left);
    const std::vector<FeatureObservation> matches = matcher.match(left, right, frame);
    left_total += frame.features.size();
    matched_total += matches.size();
    std::map<int64_t, const FeatureObservation*> by_id;
    for (const auto& f : frame.features) by_id[f.id] = &f;
    for (const FeatureObservation& m : matches) {
      const FeatureObservation& l = *by_id.at(m.id);
      double z;
      if (!depthAt(sink.left_depth[k], l.u, l.v, &z)) continue;
      const Eigen::Vector3d P1 =
          matcher.rotationCam1FromCam0() * Eigen::Vector3d(l.x * z, l.y * z, z) + matcher.translationCam1FromCam0();
      errors.push_back(focal * (m.x - P1.x() / P1.z()));
    }
  }
  ASSERT_GT(errors.size(), 300u);
  double mean = 0;
  for (double e : errors) mean += e;
  mean /= errors.size();
  std::vector<double> abs_errors;
  for (double e : errors) abs_errors.push_back(std::abs(e));
  std::nth_element(abs_errors.begin(), abs_errors.begin() + abs_errors.size() / 2, abs_errors.end());
  const double median_abs = abs_errors[abs_errors.size() / 2];
  std::printf("%zu of %zu features matched, %zu with true depth: mean error %+.3f px, median |error| %.3f px\n",
              matched_total, left_total, errors.size(), mean, median_abs);
  EXPECT_GT(matched_total, left_total / 2);
  EXPECT_LT(std::abs(mean), 0.05);
  EXPECT_LT(median_abs, 0.15);
}

TEST(StereoMatcherOnSim, EcmdPairsMatchWithoutDisparityBias) { expectUnbiasedMatches(LayoutKind::kEcmd); }
TEST(StereoMatcherOnSim, ViodePairsMatchWithoutDisparityBias) { expectUnbiasedMatches(LayoutKind::kViode); }

}  // namespace
}  // namespace sim
}  // namespace e2vins
