// Window SfM against the synthetic ground truth (up to a similarity).
#include <gtest/gtest.h>

#include "e2vins/estimator/sfm.h"
#include "synthetic_window.h"

namespace e2vins::test {
namespace {

std::vector<std::map<int64_t, Eigen::Vector2d>> featuresOf(const SyntheticWindow& w) {
  std::vector<std::map<int64_t, Eigen::Vector2d>> f;
  for (const InitFrame& frame : w.frames) f.push_back(frame.features);
  return f;
}

TEST(Triangulation, DltIsExactOnNoiseFreeViews) {
  const Eigen::Vector3d X(0.3, -0.2, 5.0);
  std::vector<Eigen::Matrix3d> R;
  std::vector<Eigen::Vector3d> t;
  std::vector<Eigen::Vector2d> obs;
  for (int i = 0; i < 3; ++i) {
    R.push_back(Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitY()).toRotationMatrix());
    t.push_back(Eigen::Vector3d(-0.3 * i, 0.1 * i, 0.0));
    const Eigen::Vector3d pc = R.back() * X + t.back();
    obs.push_back(pc.head<2>() / pc.z());
  }
  EXPECT_LT((triangulateDlt(R, t, obs) - X).norm(), 1e-9);
}

TEST(WindowSfm, MatchesTruthUpToSimilarity) {
  WindowSpec spec;
  const SyntheticWindow w = makeWindow(spec);
  SfmResult sfm;
  std::string reason;
  ASSERT_TRUE(solveWindowSfm(featuresOf(w), SfmOptions(), &sfm, &reason)) << reason;
  ASSERT_EQ(sfm.q_wc.size(), w.frames.size());
  EXPECT_EQ(sfm.partner_frame, static_cast<int>(w.frames.size()) - 1);
  EXPECT_LT(sfm.reprojection_rms * 460.0, 1.0);  // px at f = 460, noise is 0.5 px

  const int ref = sfm.reference_frame;
  const Eigen::Matrix3d R_wc_ref = w.truth[ref].R * w.R_bc;
  const Eigen::Vector3d p_wc_ref = w.truth[ref].p + w.truth[ref].R * w.t_bc;
  const int last = sfm.partner_frame;
  const Eigen::Vector3d p_wc_last = w.truth[last].p + w.truth[last].R * w.t_bc;
  const double scale = (p_wc_last - p_wc_ref).norm() / sfm.p_wc[last].norm();
  double worst_rotation = 0.0, worst_position = 0.0;
  for (size_t k = 0; k < w.frames.size(); ++k) {
    const Eigen::Matrix3d R_true = R_wc_ref.transpose() * w.truth[k].R * w.R_bc;
    const Eigen::Vector3d p_true =
        R_wc_ref.transpose() * (w.truth[k].p + w.truth[k].R * w.t_bc - p_wc_ref);
    worst_rotation = std::max(worst_rotation, rotationAngleDeg(R_true, sfm.q_wc[k].toRotationMatrix()));
    worst_position = std::max(worst_position, (scale * sfm.p_wc[k] - p_true).norm());
  }
  std::printf("SfM: ref %d, parallax %.1f px (rotation-free %.1f px), %zu landmarks, rms %.3f px,"
              " worst rot %.4f deg, worst pos %.4f m\n",
              ref, sfm.pair_parallax * 460.0, sfm.pair_translation_parallax * 460.0,
              sfm.landmarks.size(), sfm.reprojection_rms * 460.0, worst_rotation, worst_position);
  EXPECT_LT(worst_rotation, 0.2);
  EXPECT_LT(worst_position, 0.02);
}

// Tracks that live only a few frames (forward motion past near walls,
// movers occluding), and the latest frame sees only tracks begun in the
// two frames before it: no frame shares enough parallax with the latest, pairs
// inside the window do, and the rest of the window is chained to them.
TEST(WindowSfm, ShortTracksUseAPairInsideTheWindow) {
  WindowSpec spec;
  spec.num_landmarks = 400;
  const SyntheticWindow w = makeWindow(spec);
  const int n = static_cast<int>(w.frames.size());
  constexpr int kLife = 5;
  auto frames = featuresOf(w);
  for (int k = 0; k < n; ++k)
    for (auto it = frames[k].begin(); it != frames[k].end();) {
      const int first = static_cast<int>(it->first % (n - 1));
      const bool seen = k >= first && k < first + kLife && (k < n - 1 || first >= n - 3);
      it = seen ? std::next(it) : frames[k].erase(it);
    }
  // Every pair needs a 3-frame baseline's parallax.
  SfmOptions options;
  options.min_parallax = 60.0 / 460.0;
  SfmOptions latest_only = options;
  latest_only.pair_inside_window = false;
  SfmResult sfm;
  std::string reason;
  ASSERT_FALSE(solveWindowSfm(frames, latest_only, &sfm, &reason));
  std::printf("latest only: %s\n", reason.c_str());

  ASSERT_TRUE(solveWindowSfm(frames, options, &sfm, &reason)) << reason;
  ASSERT_EQ(sfm.q_wc.size(), w.frames.size());
  EXPECT_LT(sfm.partner_frame, n - 1);
  const int ref = sfm.reference_frame, partner = sfm.partner_frame;
  auto cameraPosition = [&](int k) { return Eigen::Vector3d(w.truth[k].p + w.truth[k].R * w.t_bc); };
  const Eigen::Matrix3d R_wc_ref = w.truth[ref].R * w.R_bc;
  const double scale = (cameraPosition(partner) - cameraPosition(ref)).norm() / sfm.p_wc[partner].norm();
  double worst_rotation = 0.0, worst_position = 0.0, path = 0.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix3d R_true = R_wc_ref.transpose() * w.truth[k].R * w.R_bc;
    const Eigen::Vector3d p_true = R_wc_ref.transpose() * (cameraPosition(k) - cameraPosition(ref));
    worst_rotation = std::max(worst_rotation, rotationAngleDeg(R_true, sfm.q_wc[k].toRotationMatrix()));
    worst_position = std::max(worst_position, (scale * sfm.p_wc[k] - p_true).norm());
    if (k > 0) path += (cameraPosition(k) - cameraPosition(k - 1)).norm();
  }
  std::printf("pair %d-%d, parallax %.1f px, worst rot %.4f deg, worst pos %.4f m of %.2f m\n", ref, partner,
              sfm.pair_parallax * 460.0, worst_rotation, worst_position, path);
  EXPECT_LT(worst_rotation, 0.3);
  EXPECT_LT(worst_position, 0.02 * path);
}

TEST(WindowSfm, RejectsNonFiniteObservation) {
  WindowSpec spec;
  SyntheticWindow w = makeWindow(spec);
  w.frames[3].features.begin()->second.x() = std::nan("");
  SfmResult sfm;
  std::string reason;
  EXPECT_FALSE(solveWindowSfm(featuresOf(w), SfmOptions(), &sfm, &reason));
  EXPECT_NE(reason.find("non-finite"), std::string::npos) << reason;
}

}  // namespace
}  // namespace e2vins::test
