// The affine refinement of KLT matches: under a zoom (a camera moving
// towards the surface) it finds the true position where translation-only
// KLT is pulled off, and it keeps sub-pixel accuracy under pure shifts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "e2vins/feature_tracker/affine_refinement.h"
#include "tracker_test_util.h"

namespace e2vins {
namespace {

constexpr int kWidth = 320, kHeight = 240;

// next(x) = prev(c + (x - c) / zoom - shift): points move from p to c + zoom (p - c) + zoom * shift.
cv::Mat zoomed(const cv::Mat& prev, const cv::Point2f& centre, double zoom, const cv::Point2f& shift) {
  cv::Mat m = (cv::Mat_<double>(2, 3) << zoom, 0, centre.x * (1 - zoom) + zoom * shift.x, 0, zoom,
               centre.y * (1 - zoom) + zoom * shift.y);
  cv::Mat out;
  cv::warpAffine(prev, out, m, prev.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

cv::Point2f mapped(const cv::Point2f& p, const cv::Point2f& centre, double zoom, const cv::Point2f& shift) {
  return centre + zoom * (p - centre) + zoom * shift;
}

std::vector<cv::Point2f> gridPoints(int step, int margin) {
  std::vector<cv::Point2f> pts;
  for (int y = margin; y < kHeight - margin; y += step)
    for (int x = margin; x < kWidth - margin; x += step) pts.emplace_back(x + 0.37f, y + 0.61f);
  return pts;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Errors {
  double klt = 0.0, refined = 0.0;
  int refined_count = 0, total = 0;
};

// KLT (the tracker's 11 px window) then the refinement, against the exact positions.
Errors trackAndRefine(const cv::Mat& prev, const cv::Mat& next, const cv::Point2f& centre, double zoom,
                      const cv::Point2f& shift) {
  const std::vector<cv::Point2f> pts = gridPoints(16, 24);
  std::vector<cv::Point2f> klt;
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(prev, next, pts, klt, status, err, cv::Size(11, 11), 3,
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));
  std::vector<double> e_klt, e_ref;
  Errors out;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!status[i]) continue;
    const cv::Point2f truth = mapped(pts[i], centre, zoom, shift);
    cv::Point2f refined = klt[i];
    out.refined_count += refineAffine(prev, next, pts[i], &refined) ? 1 : 0;
    ++out.total;
    e_klt.push_back(cv::norm(klt[i] - truth));
    e_ref.push_back(cv::norm(refined - truth));
  }
  out.klt = median(e_klt);
  out.refined = median(e_ref);
  return out;
}

cv::Mat texture(unsigned seed) { return test::to8u(test::makeTexture(kWidth, kHeight, seed, 6, 1.2)); }

TEST(AffineRefinement, RemovesTheBiasOfTranslationOnlyKltUnderZoom) {
  const cv::Mat prev = texture(3);
  const cv::Point2f centre(0.5f * kWidth, 0.5f * kHeight), shift(0.3f, -0.2f);
  for (double zoom : {1.03, 1.06, 0.95}) {
    const Errors e = trackAndRefine(prev, zoomed(prev, centre, zoom, shift), centre, zoom, shift);
    std::printf("[ zoom %.2f ] median error KLT %.3f px, refined %.3f px (%d of %d refined)\n", zoom, e.klt,
                e.refined, e.refined_count, e.total);
    EXPECT_GT(e.refined_count, 0.9 * e.total) << "zoom " << zoom;
    EXPECT_LT(e.refined, 0.05) << "zoom " << zoom;
    EXPECT_LT(e.refined, 0.5 * e.klt) << "zoom " << zoom;
  }
}

TEST(AffineRefinement, KeepsSubPixelShifts) {
  // Exact sub-pixel shifts (Fourier phase ramps), no interpolation error.
  const test::Scene scene(kWidth, kHeight, 5, 100, 6, 1.2);
  const cv::Mat prev = scene.view(0.0, 0.0);
  const cv::Point2f centre(0.5f * kWidth, 0.5f * kHeight);
  for (const cv::Point2f shift : {cv::Point2f(0.25f, 0.0f), cv::Point2f(-1.5f, 0.75f), cv::Point2f(3.3f, 2.1f)}) {
    const Errors e = trackAndRefine(prev, scene.view(shift.x, shift.y), centre, 1.0, shift);
    std::printf("[ shift %.2f %.2f ] median error KLT %.3f px, refined %.3f px\n", shift.x, shift.y, e.klt, e.refined);
    EXPECT_LT(e.refined, 0.03) << "shift " << shift;
    EXPECT_LT(e.refined, e.klt + 0.01) << "shift " << shift;
  }
}

// A drive towards a textured wall: frame k is the base image zoomed by
// 1.5 % per frame about the centre, with sensor noise. Frame-to-frame
// matching adds every frame's error to the track; matching against the
// first patch with the accumulated warp does not.
TEST(AffineRefinement, AnchoredMatchingDoesNotAccumulateError) {
  // Low contrast (a quarter of the usual), so that the noise matters.
  cv::Mat base;
  texture(9).convertTo(base, CV_8U, 0.25, 96.0);
  const cv::Point2f centre(0.5f * kWidth, 0.5f * kHeight), no_shift(0.0f, 0.0f);
  constexpr int kFrames = 25;
  cv::RNG rng(4);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < kFrames; ++k) {
    cv::Mat f;
    zoomed(base, centre, std::pow(1.015, k), no_shift).convertTo(f, CV_32F);
    cv::Mat noise(f.size(), CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
    f += noise;
    frames.push_back(test::to8u(f));
  }
  // Points that stay inside the image to the last frame.
  std::vector<cv::Point2f> starts;
  for (const cv::Point2f& p : gridPoints(12, 24))
    if (cv::norm(p - centre) < 75.0) starts.push_back(p);
  ASSERT_GT(starts.size(), 50u);

  std::vector<double> chained_error, anchored_error;
  int chained_failures = 0, anchored_failures = 0;
  for (const cv::Point2f& start : starts) {
    cv::Point2f chained = start, anchored = start;
    AffineTemplate anchor;
    ASSERT_TRUE(anchor.build(frames[0], start, AffineRefinementParams()));
    Eigen::Matrix2f warp = Eigen::Matrix2f::Identity();
    bool chained_ok = true, anchored_ok = true;
    for (int k = 1; k < kFrames; ++k) {
      const double step = std::pow(1.015, k) / std::pow(1.015, k - 1);
      // Guesses as KLT would give them: near, not exact.
      cv::Point2f next = centre + step * (chained - centre);
      chained_ok = chained_ok && refineAffine(frames[k - 1], frames[k], chained, &next);
      chained = next;
      cv::Point2f a = centre + step * (anchored - centre);
      anchored_ok = anchored_ok && anchor.align(frames[k], &a, &warp, AffineRefinementParams());
      anchored = a;
    }
    chained_failures += chained_ok ? 0 : 1;
    anchored_failures += anchored_ok ? 0 : 1;
    if (!chained_ok || !anchored_ok) continue;
    const cv::Point2f truth = mapped(start, centre, std::pow(1.015, kFrames - 1), no_shift);
    chained_error.push_back(cv::norm(chained - truth));
    anchored_error.push_back(cv::norm(anchored - truth));
  }
  std::printf("[ failures ] frame to frame %d, anchored %d of %zu\n", chained_failures, anchored_failures, starts.size());
  EXPECT_LT(anchored_failures, 0.05 * starts.size());
  ASSERT_GT(anchored_error.size(), 0.5 * starts.size());
  const double chained = median(chained_error), anchored = median(anchored_error);
  std::printf("[ %d frames, zoom %.2f ] median end-point error: frame to frame %.3f px, anchored %.3f px\n", kFrames,
              std::pow(1.015, kFrames - 1), chained, anchored);
  EXPECT_LT(anchored, 0.15);
  EXPECT_LT(anchored, 0.6 * chained);
}

TEST(AffineRefinement, LeavesThePointWhereThereIsNothingToFit) {
  const cv::Mat flat(kHeight, kWidth, CV_8UC1, cv::Scalar(128));
  cv::Point2f point(100.2f, 80.7f);
  EXPECT_FALSE(refineAffine(flat, flat, cv::Point2f(100.0f, 80.0f), &point));
  EXPECT_EQ(point, cv::Point2f(100.2f, 80.7f));

  // A single straight edge fixes only one direction.
  cv::Mat edge = flat.clone();
  edge.colRange(100, kWidth).setTo(200);
  cv::GaussianBlur(edge, edge, cv::Size(0, 0), 1.5);
  EXPECT_FALSE(refineAffine(edge, edge, cv::Point2f(100.0f, 80.0f), &point));
  EXPECT_EQ(point, cv::Point2f(100.2f, 80.7f));

  // The patch does not fit inside the image.
  const cv::Mat tex = texture(7);
  cv::Point2f at_border(3.0f, 50.0f);
  EXPECT_FALSE(refineAffine(tex, tex, cv::Point2f(3.0f, 50.0f), &at_border));
  EXPECT_EQ(at_border, cv::Point2f(3.0f, 50.0f));
}

TEST(AffineRefinement, RejectsAFitThatRunsAway) {
  // Unrelated images: whatever the fit does, it must not move the point far.
  const cv::Mat a = texture(11), b = texture(12);
  const std::vector<cv::Point2f> pts = gridPoints(20, 24);
  for (const cv::Point2f& p : pts) {
    cv::Point2f q = p;
    if (refineAffine(a, b, p, &q)) {
      EXPECT_LE(cv::norm(q - p), AffineRefinementParams().max_shift + 1e-4);
    } else {
      EXPECT_EQ(q, p);
    }
  }
}

}  // namespace
}  // namespace e2vins
