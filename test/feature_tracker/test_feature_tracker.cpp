#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "e2vins/feature_tracker/feature_tracker.h"
#include "tracker_test_util.h"

namespace e2vins {
namespace {

using test::makeTexture;
using test::makeTrackerConfig;
using test::Scene;
using test::to8u;

std::map<int64_t, FeatureObservation> byId(const FeatureFrame& frame) {
  std::map<int64_t, FeatureObservation> out;
  for (const FeatureObservation& f : frame.features) out[f.id] = f;
  return out;
}

// A 21x21 KLT window that sticks out of the image sees content that left or
// entered the view; accuracy is asserted on the features clear of that.
bool windowInside(const FeatureObservation& f, int width = 752, int height = 480) {
  const double r = 11.0;
  return f.u >= r && f.v >= r && f.u < width - r && f.v < height - r;
}

// Features tracked from frame a to frame b must have moved by (dx, dy).
void expectMotion(const FeatureFrame& a, const FeatureFrame& b, double dx, double dy,
                  size_t min_tracked) {
  const auto prev = byId(a);
  size_t tracked = 0, checked = 0;
  double worst = 0.0, sum_sq = 0.0;
  for (const FeatureObservation& f : b.features) {
    auto it = prev.find(f.id);
    if (it == prev.end()) continue;
    ++tracked;
    if (!windowInside(f) || !windowInside(it->second)) continue;
    ++checked;
    const double ex = f.u - it->second.u - dx, ey = f.v - it->second.v - dy;
    worst = std::max(worst, std::hypot(ex, ey));
    sum_sq += ex * ex + ey * ey;
    EXPECT_NEAR(f.u - it->second.u, dx, 0.1) << "id " << f.id << " at " << f.u << "," << f.v;
    EXPECT_NEAR(f.v - it->second.v, dy, 0.1) << "id " << f.id << " at " << f.u << "," << f.v;
  }
  EXPECT_GE(tracked, min_tracked);
  EXPECT_GE(checked, min_tracked * 8 / 10);
  std::printf("  motion (%.2f, %.2f): tracked %zu, checked %zu, rms error %.4f px, worst %.4f px\n", dx,
              dy, tracked, checked, checked ? std::sqrt(sum_sq / checked) : 0.0, worst);
}

TEST(FeatureTracker, SubPixelTranslationIsRecovered) {
  FeatureTracker tracker(makeTrackerConfig(), 0);
  const Scene scene(752, 480, 1);
  const FeatureFrame f0 = tracker.track(0.0, scene.view(0, 0));
  ASSERT_EQ(f0.features.size(), 150u);
  const FeatureFrame f1 = tracker.track(0.05, scene.view(0.3, -0.45));
  expectMotion(f0, f1, 0.3, -0.45, 145);
}

TEST(FeatureTracker, LargerMotionAcrossPyramidLevels) {
  FeatureTracker tracker(makeTrackerConfig(), 0);
  const Scene scene(752, 480, 2);
  const FeatureFrame f0 = tracker.track(0.0, scene.view(0, 0));
  const FeatureFrame f1 = tracker.track(0.05, scene.view(7.6, -4.3));
  expectMotion(f0, f1, 7.6, -4.3, 135);
  // Pyramid: 15 px in one frame is still followed.
  FeatureTracker fast(makeTrackerConfig(), 0);
  const FeatureFrame g0 = fast.track(0.0, scene.view(0, 0));
  const FeatureFrame g1 = fast.track(0.05, scene.view(-12.2, 9.5));
  expectMotion(g0, g1, -12.2, 9.5, 120);
}

TEST(FeatureTracker, UndistortedCoordinatesComeFromTheCameraModel) {
  Config config = makeTrackerConfig();
  PinholeCamera::Params p;
  p.width = 752;
  p.height = 480;
  p.fx = 380;
  p.fy = 375;
  p.cx = 370;
  p.cy = 245;
  p.k1 = -0.28;
  p.k2 = 0.07;
  p.p1 = 1e-4;
  p.p2 = -2e-4;
  config.cameras[0].model = std::make_shared<PinholeCamera>(p);
  FeatureTracker tracker(config, 0);
  const FeatureFrame f0 = tracker.track(0.0, Scene(752, 480, 3).view(0, 0));
  ASSERT_FALSE(f0.features.empty());
  for (const FeatureObservation& f : f0.features) {
    const Eigen::Vector2d xy = config.cameras[0].model->undistort({f.u, f.v});
    EXPECT_NEAR(f.x, xy.x(), 1e-9);
    EXPECT_NEAR(f.y, xy.y(), 1e-9);
    // And projecting back lands on the pixel.
    Eigen::Vector2d pixel;
    ASSERT_TRUE(config.cameras[0].model->project({f.x, f.y, 1.0}, &pixel));
    EXPECT_NEAR(pixel.x(), f.u, 1e-3);
    EXPECT_NEAR(pixel.y(), f.v, 1e-3);
  }
}

TEST(FeatureTracker, FisheyeRaysBeyond90DegreesAreNotUsed) {
  // Equidistant fisheye, theta = r / 190: pixels farther than 190 * pi / 2
  // = 298 px from the centre look backwards and have no normalized point.
  Config config = makeTrackerConfig();
  KannalaBrandtCamera::Params p;
  p.width = 752;
  p.height = 480;
  p.mu = p.mv = 190;
  p.u0 = 376;
  p.v0 = 240;
  config.cameras[0].model = std::make_shared<KannalaBrandtCamera>(p);
  config.max_cnt = 300;
  config.min_dist = 20;
  FeatureTracker tracker(config, 0);
  const Scene scene(752, 480, 16);
  tracker.track(0.0, scene.view(0, 0));
  const FeatureFrame f1 = tracker.track(0.05, scene.view(1.5, 0.5));
  size_t wide = 0;
  for (const FeatureObservation& f : f1.features) {
    const double r = std::hypot(f.u - 376, f.v - 240);
    EXPECT_LT(r, 190 * M_PI / 2) << "feature behind the camera plane kept";
    ASSERT_TRUE(std::isfinite(f.x) && std::isfinite(f.y) && std::isfinite(f.vx) && std::isfinite(f.vy));
    const Eigen::Vector3d ray = config.cameras[0].model->lift({f.u, f.v});
    EXPECT_NEAR(f.x, ray.x() / ray.z(), 1e-9);
    EXPECT_NEAR(f.y, ray.y() / ray.z(), 1e-9);
    wide += r > 250;
  }
  EXPECT_GT(wide, 5u);  // the wide-angle ring is still used
}

TEST(FeatureTracker, VelocityMatchesKnownMotion) {
  FeatureTracker tracker(makeTrackerConfig(), 0);
  const Scene scene(752, 480, 4);
  const double dt = 0.05, dx = 2.5, dy = -1.25;  // px per frame
  tracker.track(0.0, scene.view(0, 0));
  const FeatureFrame f1 = tracker.track(dt, scene.view(dx, dy));
  const FeatureFrame f2 = tracker.track(2 * dt, scene.view(2 * dx, 2 * dy));
  const double vx = dx / 376.0 / dt, vy = dy / 376.0 / dt;  // 1/s on the normalized plane
  const auto first = byId(f1);
  size_t checked = 0;
  double worst = 0.0;
  for (const FeatureObservation& f : f2.features) {
    if (!first.count(f.id)) {
      EXPECT_EQ(f.vx, 0.0);  // a new feature has no velocity yet
      EXPECT_EQ(f.vy, 0.0);
      continue;
    }
    if (!windowInside(f)) continue;
    EXPECT_NEAR(f.vx, vx, 0.1 / 376.0 / dt);
    EXPECT_NEAR(f.vy, vy, 0.1 / 376.0 / dt);
    worst = std::max(worst, std::hypot(f.vx - vx, f.vy - vy));
    ++checked;
  }
  EXPECT_GT(checked, 100u);
  std::printf("  velocity (%.4f, %.4f) 1/s, worst error %.5f 1/s over %zu features\n", vx, vy, worst,
              checked);
}

TEST(FeatureTracker, ForwardBackwardCheckRejectsChangedPatch) {
  const Scene scene(752, 480, 5);
  const cv::Mat other = makeTexture(752, 480, 99, 4, 1.0);
  for (bool flow_back : {false, true}) {
    Config config = makeTrackerConfig();
    config.flow_back = flow_back;
    config.F_threshold = 0.0;  // only the check under test may reject
    FeatureTracker tracker(config, 0);
    const FeatureFrame f0 = tracker.track(0.0, scene.view(0, 0));
    // Replace the whole KLT window around a feature in the middle with
    // unrelated texture, as an occluding object would.
    const FeatureObservation* victim = nullptr;
    for (const FeatureObservation& f : f0.features) {
      if (std::abs(f.u - 376) < 150 && std::abs(f.v - 240) < 100) { victim = &f; break; }
    }
    ASSERT_NE(victim, nullptr);
    cv::Mat next = scene.viewF(0, 0);
    const cv::Rect patch(cvRound(victim->u) - 15, cvRound(victim->v) - 15, 31, 31);
    other(patch).copyTo(next(patch));
    const FeatureFrame f1 = tracker.track(0.05, to8u(next));
    const auto after = byId(f1);
    const bool survived = after.count(victim->id) > 0;
    const uint64_t failed_back = tracker.trackLosses().failed_flow_back;
    EXPECT_EQ(tracker.trackLosses().off_epipolar, 0u);
    if (flow_back) {
      EXPECT_FALSE(survived) << "changed patch passed the forward-backward check";
      EXPECT_GE(failed_back, 1u) << "the lost track is counted as failing the backward match";
      // Features away from the patch all pass it.
      for (const FeatureObservation& f : f0.features) {
        if (std::hypot(f.u - victim->u, f.v - victim->v) > 40) {
          EXPECT_TRUE(after.count(f.id)) << "unchanged feature at " << f.u << "," << f.v << " lost; patch at " << victim->u << "," << victim->v;
        }
      }
    } else {
      // Without the check the forward track alone does not notice.
      EXPECT_TRUE(survived) << "test premise: plain KLT keeps the changed patch";
      EXPECT_EQ(failed_back, 0u);
    }
  }
}

TEST(FeatureTracker, FeaturesLeavingTheImageAreDropped) {
  FeatureTracker tracker(makeTrackerConfig(), 0);
  const Scene scene(752, 480, 6);
  const FeatureFrame f0 = tracker.track(0.0, scene.view(0, 0));
  const FeatureFrame f1 = tracker.track(0.05, scene.view(12.0, 0.0));
  const auto after = byId(f1);
  size_t near_edge = 0;
  for (const FeatureObservation& f : f0.features) {
    if (f.u + 12.0 >= 752 - 1) {
      ++near_edge;
      EXPECT_EQ(after.count(f.id), 0u) << "feature at u=" << f.u << " should have left";
    }
  }
  EXPECT_GT(near_edge, 0u);
  EXPECT_GE(tracker.trackLosses().no_match, near_edge) << "tracks that left count as no match";
  for (const FeatureObservation& f : f1.features) {
    EXPECT_GE(f.u, 1.0);
    EXPECT_LT(f.u, 751.0);
    EXPECT_GE(f.v, 1.0);
    EXPECT_LT(f.v, 479.0);
  }
}

TEST(FeatureTracker, MinDistanceAndMaxCountRespected) {
  const Scene scene(752, 480, 7);
  for (int min_dist : {15, 30, 50}) {
    for (int max_cnt : {40, 150}) {
      Config config = makeTrackerConfig();
      config.min_dist = min_dist;
      config.max_cnt = max_cnt;
      FeatureTracker tracker(config, 0);
      for (int k = 0; k < 4; ++k) {
        const FeatureFrame f = tracker.track(0.05 * k, scene.view(3.0 * k, 1.5 * k));
        EXPECT_LE(static_cast<int>(f.features.size()), max_cnt);
        // Rich texture everywhere: small budgets are filled completely.
        if (max_cnt == 40) {
          EXPECT_EQ(static_cast<int>(f.features.size()), max_cnt);
        }
        for (size_t i = 0; i < f.features.size(); ++i) {
          for (size_t j = i + 1; j < f.features.size(); ++j) {
            const double d = std::hypot(f.features[i].u - f.features[j].u,
                                        f.features[i].v - f.features[j].v);
            // Mask circles are drawn at whole pixels: allow that rounding.
            EXPECT_GE(d, min_dist - 1.5) << "min_dist " << min_dist << " frame " << k;
          }
        }
      }
    }
  }
}

TEST(FeatureTracker, OlderTracksWinTheSpacing) {
  // A static textured right half, tracked from frame 0, and a textured band
  // that appears at frame 1 and slides right over a flat gap, 4 px a frame.
  // When the band's (younger) features come closer than min_dist to the
  // static (older) ones, the younger ones must go, never the older ones.
  Config config = makeTrackerConfig();
  config.F_threshold = 0.0;  // only the spacing rule may drop tracks here
  config.max_cnt = 400;
  FeatureTracker tracker(config, 0);
  const Scene right_scene(752, 480, 17), band_scene(752, 480, 18);
  const cv::Rect right(376, 0, 376, 480);
  const cv::Mat right_half = right_scene.viewF(0, 0);
  auto render = [&](int k) {
    cv::Mat img(480, 752, CV_32F, cv::Scalar(128.0f));
    right_half(right).copyTo(img(right));
    if (k >= 1) {
      const int dx = 4 * (k - 1);
      const cv::Rect band(100 + dx, 0, 200, 480);
      band_scene.viewF(dx, 0)(band).copyTo(img(band));
    }
    return to8u(img);
  };
  const FeatureFrame f0 = tracker.track(0.0, render(0));
  std::set<int64_t> old_ids;
  for (const FeatureObservation& f : f0.features) {
    if (f.u < 740) old_ids.insert(f.id);  // clear of the image edge
  }
  ASSERT_GT(old_ids.size(), 30u);
  std::map<int64_t, FeatureObservation> prev = byId(f0);
  size_t young_culled = 0;
  for (int k = 1; k <= 15; ++k) {
    const FeatureFrame f = tracker.track(0.05 * k, render(k));
    const auto now = byId(f);
    for (int64_t id : old_ids) EXPECT_TRUE(now.count(id)) << "older track " << id << " dropped at frame " << k;
    for (const auto& [id, obs] : prev) {
      // A band feature in the open, gone: only the spacing rule removes those.
      if (!old_ids.count(id) && !now.count(id) && obs.u > 290 && obs.u < 376) ++young_culled;
    }
    prev = now;
  }
  EXPECT_GT(young_culled, 0u) << "test premise: band features came close to the static ones";
  EXPECT_GE(tracker.trackLosses().crowded, young_culled) << "culled tracks count as crowded";
  std::printf("  younger tracks culled by spacing: %zu, older kept: %zu\n", young_culled, old_ids.size());
}

TEST(FeatureTracker, NoSeedsWhereDynamicityIsHigh) {
  Config config = makeTrackerConfig();
  config.dyn_mask_thresh = 0.6;
  FeatureTracker tracker(config, 0);
  const Scene scene(752, 480, 9);
  cv::Mat dyn(480, 752, CV_32F, cv::Scalar(0.1f));
  const cv::Rect moving(100, 80, 300, 250);
  dyn(moving).setTo(0.9f);
  const FeatureFrame f0 = tracker.track(0.0, scene.view(0, 0), &dyn);
  ASSERT_GT(f0.features.size(), 50u);
  for (const FeatureObservation& f : f0.features) {
    EXPECT_FALSE(moving.contains(cv::Point(cvRound(f.u), cvRound(f.v))))
        << "seeded at " << f.u << "," << f.v;
    EXPECT_NEAR(f.dynamicity, 0.1, 1e-6);  // 3x3 mean of the map, none touches the region
  }
  // Without the map, that region gets features.
  FeatureTracker plain(config, 0);
  size_t inside = 0;
  for (const FeatureObservation& f : plain.track(0.0, scene.view(0, 0)).features) {
    inside += moving.contains(cv::Point(cvRound(f.u), cvRound(f.v)));
  }
  EXPECT_GT(inside, 10u);
  // Existing tracks entering a dynamic region are kept (the estimator weighs
  // them); nothing new is seeded in a fully dynamic frame.
  cv::Mat all_dynamic(480, 752, CV_32F, cv::Scalar(1.0f));
  const FeatureFrame f1 = tracker.track(0.05, scene.view(0.5, 0.5), &all_dynamic);
  EXPECT_GE(f1.features.size(), f0.features.size() - 5);
  const auto before = byId(f0);
  for (const FeatureObservation& f : f1.features) {
    EXPECT_DOUBLE_EQ(f.dynamicity, 1.0);
    EXPECT_TRUE(before.count(f.id)) << "new feature seeded in a fully dynamic frame";
  }
}

TEST(FeatureTracker, IdsPersistAndNewIdsAreUnique) {
  Config config = makeTrackerConfig();
  config.max_cnt = 120;
  FeatureTracker tracker(config, 0);
  const Scene scene(752, 480, 10, 150);
  std::set<int64_t> ever;
  std::map<int64_t, FeatureObservation> prev;
  for (int k = 0; k < 15; ++k) {
    // Pan so that features leave and new ones are seeded.
    const FeatureFrame f = tracker.track(0.05 * k, scene.view(-6.0 * k, -2.0 * k));
    std::set<int64_t> this_frame;
    for (const FeatureObservation& obs : f.features) {
      EXPECT_TRUE(this_frame.insert(obs.id).second) << "duplicate id " << obs.id << " in a frame";
      auto it = prev.find(obs.id);
      if (it != prev.end()) {
        if (!windowInside(obs)) continue;
        EXPECT_NEAR(obs.u - it->second.u, -6.0, 0.1);  // same id = same physical point
        EXPECT_NEAR(obs.v - it->second.v, -2.0, 0.1);
      } else {
        EXPECT_TRUE(ever.insert(obs.id).second) << "id " << obs.id << " reused";
      }
    }
    prev = byId(f);
  }
  EXPECT_GT(ever.size(), 150u);  // new features did appear
}

TEST(FeatureTracker, BadInputIsRejectedWithoutChangingState) {
  Config config = makeTrackerConfig();
  FeatureTracker tracker(config, 0);
  const cv::Mat tex = Scene(752, 480, 11).view(0, 0);
  const FeatureFrame f0 = tracker.track(1.0, tex);
  try {
    tracker.track(1.05, cv::Mat(240, 376, CV_8UC1, cv::Scalar(0)));
    FAIL() << "wrong size accepted";
  } catch (const TrackerInputError& e) {
    EXPECT_NE(std::string(e.what()).find("376x240"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("752x480"), std::string::npos) << e.what();
  }
  EXPECT_THROW(tracker.track(1.05, cv::Mat(480, 752, CV_8UC3)), TrackerInputError);
  EXPECT_THROW(tracker.track(0.5, tex), TrackerInputError);  // time going back
  cv::Mat small_map(10, 10, CV_32F, cv::Scalar(0));
  EXPECT_THROW(tracker.track(1.05, tex, &small_map), TrackerInputError);
  cv::Mat wrong_type(480, 752, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(tracker.track(1.05, tex, &wrong_type), TrackerInputError);
  // The good frame after all that still tracks from f0.
  const FeatureFrame f1 = tracker.track(1.05, tex);
  EXPECT_EQ(byId(f1).size(), f0.features.size());
  for (const auto& [id, obs] : byId(f0)) EXPECT_TRUE(byId(f1).count(id));

  Config no_camera = makeTrackerConfig();
  EXPECT_THROW(FeatureTracker(no_camera, 1), std::invalid_argument);
  no_camera.cameras[0].model.reset();
  EXPECT_THROW(FeatureTracker(no_camera, 0), std::invalid_argument);
}

TEST(FeatureTracker, FundamentalMatrixRejectsIndependentMotion) {
  // Sideways camera motion over three depth layers (horizontal bands moving
  // 1.5, 3 and 4.5 px: parallax, so the epipolar geometry is well defined)
  // plus an object that moves down on its own. Its features are consistent
  // KLT tracks but leave their epipolar lines by 3 px.
  const Scene far_layer(752, 480, 12), mid_layer(752, 480, 13), near_layer(752, 480, 14),
      object(752, 480, 15);
  const cv::Rect box(270, 170, 200, 140);
  const int band_top = 140, band_bottom = 340;
  auto render = [&](double t) {
    cv::Mat img = far_layer.viewF(1.5 * t, 0);
    const cv::Rect mid(0, band_top, 752, band_bottom - band_top), low(0, band_bottom, 752, 480 - band_bottom);
    mid_layer.viewF(3.0 * t, 0)(mid).copyTo(img(mid));
    near_layer.viewF(4.5 * t, 0)(low).copyTo(img(low));
    const cv::Rect obj = box + cv::Point(0, cvRound(3.0 * t));
    object.viewF(0, 3.0 * t)(obj).copyTo(img(obj));
    return to8u(img);
  };
  uint64_t off_epipolar = 0;
  auto countKept = [&](double f_threshold, size_t* object_total, size_t* object_kept,
                       size_t* static_total, size_t* static_kept) {
    Config config = makeTrackerConfig();
    config.min_dist = 15;
    config.max_cnt = 400;
    config.F_threshold = f_threshold;
    FeatureTracker tracker(config, 0);
    const FeatureFrame f0 = tracker.track(0.0, render(0.0));
    const auto after = byId(tracker.track(0.05, render(1.0)));
    off_epipolar = tracker.trackLosses().off_epipolar;
    *object_total = *object_kept = *static_total = *static_kept = 0;
    const int clear = 14;  // away from layer and object edges
    const cv::Rect inner(box.x + clear, box.y + clear, box.width - 2 * clear, box.height - 2 * clear);
    const cv::Rect outer(box.x - clear, box.y - clear, box.width + 2 * clear, box.height + 2 * clear + 3);
    for (const FeatureObservation& f : f0.features) {
      const cv::Point p(cvRound(f.u), cvRound(f.v));
      if (inner.contains(p)) {
        ++*object_total;
        *object_kept += after.count(f.id);
      } else if (!outer.contains(p) && std::abs(p.y - band_top) > clear &&
                 std::abs(p.y - band_bottom) > clear && windowInside(f) && f.u < 752 - 20) {
        ++*static_total;
        *static_kept += after.count(f.id);
      }
    }
  };
  size_t object_total, object_kept, static_total, static_kept;
  countKept(0.0, &object_total, &object_kept, &static_total, &static_kept);
  ASSERT_GE(object_total, 10u);
  EXPECT_EQ(object_kept, object_total) << "test premise: KLT alone follows the object";
  EXPECT_EQ(off_epipolar, 0u);
  countKept(1.0, &object_total, &object_kept, &static_total, &static_kept);
  std::printf("  F-RANSAC: object %zu/%zu kept, static %zu/%zu kept\n", object_kept, object_total,
              static_kept, static_total);
  EXPECT_EQ(object_kept, 0u);
  EXPECT_GE(static_kept, static_total * 95 / 100);
  EXPECT_GE(off_epipolar, object_total) << "the object's tracks count as off the epipolar lines";
}

TEST(FeatureTracker, TrackImageOnlyWhenRequested) {
  Config config = makeTrackerConfig();
  config.show_track = true;
  FeatureTracker tracker(config, 0);
  const Scene scene(752, 480, 14);
  tracker.track(0.0, scene.view(0, 0));
  tracker.track(0.05, scene.view(1.0, 0.0));
  const cv::Mat& img = tracker.trackImage();
  ASSERT_EQ(img.type(), CV_8UC3);
  ASSERT_EQ(img.size(), cv::Size(752, 480));
  // Some pixels are coloured (grey input has B == G == R everywhere).
  cv::Mat channels[3];
  cv::split(img, channels);
  EXPECT_GT(cv::countNonZero(channels[1] != channels[2]), 100);

  config.show_track = false;
  FeatureTracker quiet(config, 0);
  quiet.track(0.0, scene.view(0, 0));
  EXPECT_TRUE(quiet.trackImage().empty());
}

TEST(FeatureTracker, PublishesAtConfiguredRate) {
  // 20 Hz camera, freq 10: every second frame is published; the others are
  // tracked through but bring no new ids.
  Config config = makeTrackerConfig();
  config.freq = 10.0;
  config.max_cnt = 100;
  FeatureTracker tracker(config, 0);
  const Scene scene(752, 480, 19);
  int published = 0;
  std::map<int64_t, FeatureObservation> prev;
  for (int k = 0; k < 20; ++k) {  // one second, panning 5 px a frame
    const FeatureFrame f = tracker.track(0.05 * k, scene.view(-5.0 * k, 0));
    const bool pub = tracker.publishThisFrame();
    published += pub;
    EXPECT_EQ(pub, k % 2 == 0) << "frame " << k;
    size_t fresh = 0;
    for (const FeatureObservation& obs : f.features) {
      auto it = prev.find(obs.id);
      if (it == prev.end()) {
        ++fresh;
      } else if (windowInside(obs)) {
        EXPECT_NEAR(obs.u - it->second.u, -5.0, 0.1);  // tracked on every frame
      }
    }
    if (!pub) {
      EXPECT_EQ(fresh, 0u) << "new ids on an unpublished frame " << k;
    } else if (k > 0) {
      EXPECT_GT(fresh, 0u) << "lost features not replaced on frame " << k;
    }
    prev = byId(f);
  }
  EXPECT_EQ(published, 10);
}

}  // namespace
}  // namespace e2vins
