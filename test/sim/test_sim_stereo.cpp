// The --stereo option on short runs: cam1 sits where the layout says, sees
// the scene at the disparity of the rendered depth, gets its own noise, and
// leaves cam0's frames exactly as a mono run renders them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "e2vins/sim/options.h"
#include "e2vins/sim/sequence.h"

namespace e2vins {
namespace sim {
namespace {

struct StereoSink : SequenceSink {
  std::vector<double> left_times, right_times;
  std::vector<cv::Mat> left, right;                      // bgr8 with noise
  std::vector<RenderOutput> left_rendered, right_rendered;  // noiseless
  void onImu(const ImuSample&, const BodyState&, const Eigen::Vector3d&, const Eigen::Vector3d&) override {}
  void onFrame(double t, const cv::Mat& image, const cv::Mat&, const RenderOutput& rendered) override {
    left_times.push_back(t);
    left.push_back(image.clone());
    left_rendered.push_back({rendered.intensity.clone(), rendered.object.clone(), rendered.depth.clone()});
  }
  void onRightFrame(double t, const cv::Mat& image, const RenderOutput& rendered) override {
    right_times.push_back(t);
    right.push_back(image.clone());
    right_rendered.push_back({rendered.intensity.clone(), rendered.object.clone(), rendered.depth.clone()});
  }
  void onEvents(double, const std::vector<Event>&) override {}
};

SimOptions stereoRun(LayoutKind layout, double duration, bool stereo) {
  SimOptions o;
  o.layout = layout;
  o.level = DynamicLevel::kNone;  // a static world: every pixel obeys the depth
  o.seed = 3;
  o.duration = duration;
  o.events = false;
  o.threads = 2;
  o.stereo = stereo;
  return o;
}

StereoSink runSequence(const SimOptions& o) {
  SequenceGenerator gen(o);
  StereoSink sink;
  gen.run(&sink);
  return sink;
}

cv::Mat grey(const cv::Mat& bgr) {
  cv::Mat g;
  cv::extractChannel(bgr, g, 0);
  g.convertTo(g, CV_32F);
  return g;
}

// Bilinear sample; false outside the image.
bool sample(const cv::Mat& img, double x, double y, double* value) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= img.cols || y0 + 1 >= img.rows) return false;
  const double ax = x - x0, ay = y - y0;
  *value = (1 - ay) * ((1 - ax) * img.at<float>(y0, x0) + ax * img.at<float>(y0, x0 + 1)) +
           ay * ((1 - ax) * img.at<float>(y0 + 1, x0) + ax * img.at<float>(y0 + 1, x0 + 1));
  return true;
}

constexpr int kHalf = 5;  // 11x11 matching patches
// Mean squared x-step of intensity (in [0,1] units) of a patch worth matching:
// steps of ~0.05, six times the image noise.
constexpr double kMinGradientEnergy = 0.001;

// A patch worth matching: textured, and its depths within max_depth_ratio of
// each other (no occlusion edge; near 1: one disparity for the whole patch).
bool goodPatch(const RenderOutput& r, int x, int y, double max_depth_ratio) {
  if (x < kHalf || y < kHalf || x + kHalf >= r.depth.cols || y + kHalf >= r.depth.rows) return false;
  const cv::Rect box(x - kHalf, y - kHalf, 2 * kHalf + 1, 2 * kHalf + 1);
  double zmin, zmax;
  cv::minMaxLoc(r.depth(box), &zmin, &zmax);
  if (!std::isfinite(zmax) || zmin <= 0.0 || zmax > max_depth_ratio * zmin) return false;
  // Texture across x: only that pins a match along the epipolar line.
  double gradient_energy = 0.0;
  for (int j = box.y; j < box.y + box.height; ++j) {
    for (int i = box.x; i < box.x + box.width - 1; ++i) {
      gradient_energy += std::pow(r.intensity.at<float>(j, i + 1) - r.intensity.at<float>(j, i), 2);
    }
  }
  return gradient_energy / box.area() > kMinGradientEnergy;
}

TEST(SimStereo, FlagIsOffUnlessGivenAndDocumented) {
  const char* base[] = {"e2vins_sim", "--layout", "viode", "--level", "none", "--seed", "1",
                        "--duration", "1", "--out", "/tmp/x", "--stereo"};
  for (int argc : {11, 12}) {
    SimOptions o;
    bool help = true;
    std::string error;
    ASSERT_TRUE(parseSimOptions(argc, base, &o, &help, &error)) << error;
    EXPECT_FALSE(help);
    EXPECT_EQ(o.stereo, argc == 12);
  }
  EXPECT_NE(simUsage().find("[--stereo]"), std::string::npos);
  EXPECT_NE(simHelp().find(makeLayout(LayoutKind::kEcmd).right_image_topic), std::string::npos);
  EXPECT_NE(simHelp().find(makeLayout(LayoutKind::kViode).right_image_topic), std::string::npos);
}

TEST(SimStereo, LayoutsPutCam1OnCam0sRightWithoutRotation) {
  for (LayoutKind kind : {LayoutKind::kEcmd, LayoutKind::kViode}) {
    const Layout l = makeLayout(kind);
    const Eigen::Isometry3d cam0_T_cam1 = l.body_T_cam.inverse() * l.body_T_cam1;
    EXPECT_GT(l.stereo_baseline, 0.0);
    EXPECT_LT((cam0_T_cam1.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12) << toString(kind);
    EXPECT_LT((cam0_T_cam1.translation() - Eigen::Vector3d(l.stereo_baseline, 0, 0)).norm(), 1e-12)
        << toString(kind);
    EXPECT_FALSE(l.right_image_topic.empty());
    EXPECT_NE(l.right_image_topic, l.image_topic);
    EXPECT_NE(l.right_frame_id, l.frame_id);
  }
}

TEST(SimStereo, RightFramesShareTheStampsHaveTheirOwnNoiseAndLeaveTheLeftAlone) {
  const SimOptions stereo = stereoRun(LayoutKind::kEcmd, 0.25, true);
  const StereoSink s = runSequence(stereo);
  const StereoSink mono = runSequence(stereoRun(LayoutKind::kEcmd, 0.25, false));
  EXPECT_TRUE(mono.right.empty());
  ASSERT_GT(s.left.size(), 2u);
  ASSERT_EQ(s.right.size(), s.left.size());
  ASSERT_EQ(mono.left.size(), s.left.size());
  for (size_t k = 0; k < s.left.size(); ++k) {
    EXPECT_EQ(s.right_times[k], s.left_times[k]);
    EXPECT_EQ(s.right[k].type(), s.left[k].type());
    EXPECT_EQ(s.right[k].size(), s.left[k].size());
    EXPECT_EQ(cv::norm(s.left[k], mono.left[k], cv::NORM_INF), 0.0) << "frame " << k;
    EXPECT_GT(cv::norm(s.right[k], s.left[k], cv::NORM_L1), 0.0) << "frame " << k;

    // Noise = image - noiseless render; the two cameras' must be uncorrelated.
    const cv::Mat noise_left = grey(s.left[k]) - 255.0 * s.left_rendered[k].intensity;
    const cv::Mat noise_right = grey(s.right[k]) - 255.0 * s.right_rendered[k].intensity;
    cv::Scalar ml, sl, mr, sr;
    cv::meanStdDev(noise_left, ml, sl);
    cv::meanStdDev(noise_right, mr, sr);
    const double expected_sigma = 255.0 * SequenceGenerator::kImageNoise;
    EXPECT_NEAR(sr[0], expected_sigma, 0.3 * expected_sigma);
    const double covariance = cv::mean((noise_left - ml[0]).mul(noise_right - mr[0]))[0];
    const double correlation = covariance / (sl[0] * sr[0]);
    EXPECT_LT(std::abs(correlation), 0.1) << "frame " << k;
  }
}

// VIODE's camera has no distortion, so the pair is rectified: a point at depth
// z in cam0 shows up fx * baseline / z pixels further left in cam1.
TEST(SimStereo, BlockMatchingFindsTheDisparityOfTheRenderedDepth) {
  const SimOptions o = stereoRun(LayoutKind::kViode, 0.1, true);
  SequenceGenerator gen(o);
  StereoSink s;
  gen.run(&s);
  const Layout& l = gen.layout();
  ASSERT_EQ(l.camera.k1, 0.0);
  ASSERT_EQ(l.camera.k2, 0.0);
  ASSERT_EQ(s.right.size(), s.left.size());
  const int max_disparity = 48;
  size_t checked = 0, within = 0;
  double worst = 0.0, error_sum = 0.0;
  for (size_t k = 0; k < s.left.size(); ++k) {
    const cv::Mat left = grey(s.left[k]), right = grey(s.right[k]);
    const RenderOutput& r = s.left_rendered[k];
    for (int y = 20; y < left.rows - 20; y += 13) {
      for (int x = max_disparity + kHalf + 1; x < left.cols - kHalf - 1; x += 11) {
        if (!goodPatch(r, x, y, 1.03)) continue;
        const double expected = l.camera.fx * l.stereo_baseline / r.depth.at<float>(y, x);
        if (expected > max_disparity - 2) continue;
        // SSD of the left patch against the right image shifted left by d (bilinear).
        auto ssdAt = [&](double d) {
          double sum = 0.0, v = 0.0;
          for (int j = -kHalf; j <= kHalf; ++j) {
            for (int i = -kHalf; i <= kHalf; ++i) {
              sample(right, x + i - d, y + j, &v);
              sum += std::pow(v - left.at<float>(y + j, x + i), 2);
            }
          }
          return sum;
        };
        // Whole pixels first, then 0.05 px steps around the best; x leaves room
        // for every shift, so all samples are inside the image.
        int coarse = 0;
        double best = ssdAt(0);
        for (int d = 1; d <= max_disparity; ++d) {
          const double v = ssdAt(d);
          if (v < best) {
            best = v;
            coarse = d;
          }
        }
        double found = coarse;
        for (double d = std::max(0.0, coarse - 1.0); d <= coarse + 1.0 + 1e-9; d += 0.05) {
          const double v = ssdAt(d);
          if (v < best) {
            best = v;
            found = d;
          }
        }
        const double error = std::abs(found - expected);
        ++checked;
        within += error < 0.5;
        worst = std::max(worst, error);
        error_sum += error;
      }
    }
  }
  std::printf("block matching: %zu of %zu textured pixels within 0.5 px of fx b / z (mean %.3f, worst %.2f px)\n",
              within, checked, error_sum / std::max<size_t>(checked, 1), worst);
  ASSERT_GE(checked, 30u);
  // A patch or two at a facade's edge may still match the wrong surface.
  EXPECT_GE(within, static_cast<size_t>(std::ceil(0.95 * checked)));
  // Disparities here are 1-2.6 px: half the baseline would be off by ~1 px.
  EXPECT_LT(error_sum / checked, 0.15);
}

// ECMD's camera is strongly distorted: there, each pixel of a left patch is
// carried to cam1 through its rendered depth and the written extrinsics, and
// the right image must match there better than half a pixel to either side.
TEST(SimStereo, DistortedPairMatchesThroughDepthAndExtrinsics) {
  const SimOptions o = stereoRun(LayoutKind::kEcmd, 0.1, true);
  SequenceGenerator gen(o);
  StereoSink s;
  gen.run(&s);
  const CameraModel& cam = *gen.camera();
  const Eigen::Isometry3d cam1_T_cam0 = gen.layout().body_T_cam1.inverse() * gen.layout().body_T_cam;
  ASSERT_EQ(s.right.size(), s.left.size());
  size_t checked = 0, within = 0;
  for (size_t k = 0; k < s.left.size(); ++k) {
    const cv::Mat left = grey(s.left[k]), right = grey(s.right[k]);
    const RenderOutput& r = s.left_rendered[k];
    for (int y = 15; y < left.rows - 15; y += 17) {
      for (int x = 15; x < left.cols - 15; x += 13) {
        if (!goodPatch(r, x, y, 1.3)) continue;  // each pixel is warped by its own depth
        // SSD of the warped patch with the right image shifted by dx along x.
        auto ssdAt = [&](double dx, double* ssd) {
          *ssd = 0.0;
          for (int j = -kHalf; j <= kHalf; ++j) {
            for (int i = -kHalf; i <= kHalf; ++i) {
              const Eigen::Vector2d px(x + i, y + j);
              const Eigen::Vector3d p0 = cam.lift(px) * r.depth.at<float>(y + j, x + i);  // lift: z = 1
              Eigen::Vector2d q;
              double v;
              if (!cam.project(cam1_T_cam0 * p0, &q) || !sample(right, q.x() + dx, q.y(), &v)) return false;
              *ssd += std::pow(v - left.at<float>(y + j, x + i), 2);
            }
          }
          return true;
        };
        double best_dx = 0.0, best = std::numeric_limits<double>::infinity(), ssd;
        bool inside = true;
        for (double dx = -3.0; dx <= 3.0 + 1e-9 && inside; dx += 0.25) {
          inside = ssdAt(dx, &ssd);
          if (inside && ssd < best) {
            best = ssd;
            best_dx = dx;
          }
        }
        if (!inside) continue;
        ++checked;
        within += std::abs(best_dx) <= 0.5;
      }
    }
  }
  std::printf("distorted pair: %zu of %zu warped patches best matched within 0.5 px\n", within, checked);
  ASSERT_GE(checked, 30u);
  EXPECT_GE(within, static_cast<size_t>(std::ceil(0.95 * checked)));
}

}  // namespace
}  // namespace sim
}  // namespace e2vins
