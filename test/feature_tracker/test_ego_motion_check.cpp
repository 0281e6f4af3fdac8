// The ego-motion check on synthetic two-view geometry: static points agree
// with the camera's motion, points on a mover do not.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>

#include "e2vins/feature_tracker/ego_motion_check.h"

namespace e2vins {
namespace {

struct TwoViews {
  std::vector<Eigen::Vector2d> prev, cur;
  std::vector<bool> moving;
  Eigen::Matrix3d R_cur_prev;
  Eigen::Vector3d t_cur;  // camera translation in the later frame: x_cur = R x_prev + t
};

// Forward motion (z) with sway and a small rotation; a mover of `movers`
// points with its own velocity. Pixel noise at focal 250.
TwoViews makeViews(int statics, int movers, const Eigen::Vector3d& mover_motion, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-0.7, 0.7), uy(-0.5, 0.5), depth(4.0, 30.0);
  std::normal_distribution<double> noise(0.0, 0.3 / 250.0);
  TwoViews v;
  v.R_cur_prev = Eigen::AngleAxisd(0.02, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  v.t_cur = Eigen::Vector3d(0.05, -0.02, -0.45);  // the camera moves 0.45 m forward: points come nearer
  auto add = [&](bool moving) {
    const double d = moving ? std::uniform_real_distribution<double>(6.0, 10.0)(rng) : depth(rng);
    const Eigen::Vector3d X_prev = d * Eigen::Vector3d(ux(rng), uy(rng), 1.0);
    Eigen::Vector3d X_cur = v.R_cur_prev * X_prev + v.t_cur;
    if (moving) X_cur += mover_motion;
    if (X_cur.z() < 0.5) return;
    v.prev.push_back(X_prev.head<2>() / X_prev.z() + Eigen::Vector2d(noise(rng), noise(rng)));
    v.cur.push_back(X_cur.head<2>() / X_cur.z() + Eigen::Vector2d(noise(rng), noise(rng)));
    v.moving.push_back(moving);
  };
  for (int i = 0; i < statics; ++i) add(false);
  for (int i = 0; i < movers; ++i) add(true);
  return v;
}

EgoMotionCheckOptions options250() {
  EgoMotionCheckOptions o;
  o.focal = 250.0;
  return o;
}

// A close mover crossing on 30 % of the tracks: the static majority gives
// the motion; most informative mover tracks are inconsistent, almost no
// static one is. (When the movers' tracks with parallax outnumber the static
// ones, two views cannot tell which rigid motion is the camera's.)
TEST(EgoMotionCheck, SeparatesACrossingMoverFromTheStaticScene) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const TwoViews v = makeViews(140, 60, Eigen::Vector3d(0.45, 0.0, 0.0), seed);
    Eigen::Vector3d t;
    const auto verdict = checkEgoMotion(v.prev, v.cur, v.R_cur_prev, options250(), &t);
    int static_bad = 0, statics = 0, mover_caught = 0, movers = 0;
    for (size_t i = 0; i < verdict.size(); ++i) {
      if (verdict[i] == EgoMotionVerdict::kUndecided) continue;
      const bool bad = verdict[i] == EgoMotionVerdict::kInconsistent;
      if (v.moving[i]) {
        ++movers;
        mover_caught += bad;
      } else {
        ++statics;
        static_bad += bad;
      }
    }
    std::printf("seed %u: %d of %d static and %d of %d mover tracks with parallax inconsistent\n", seed, static_bad,
                statics, mover_caught, movers);
    ASSERT_GT(statics, 60);
    ASSERT_GT(movers, 30);
    EXPECT_LT(static_bad, 0.05 * statics) << "seed " << seed;
    EXPECT_GT(mover_caught, 0.8 * movers) << "seed " << seed;
    EXPECT_GT(t.dot(v.t_cur.normalized()), 0.99) << "seed " << seed;
  }
}

// A static scene: (almost) nothing is inconsistent.
TEST(EgoMotionCheck, StaticSceneIsConsistent) {
  const TwoViews v = makeViews(200, 0, Eigen::Vector3d::Zero(), 9);
  const auto verdict = checkEgoMotion(v.prev, v.cur, v.R_cur_prev, options250());
  int bad = 0, decided = 0;
  for (EgoMotionVerdict x : verdict) {
    bad += x == EgoMotionVerdict::kInconsistent;
    decided += x != EgoMotionVerdict::kUndecided;
  }
  EXPECT_GT(decided, 150);
  EXPECT_LT(bad, 0.03 * decided);
}

// Pure rotation: no parallax left once the rotation is removed, so no verdict.
TEST(EgoMotionCheck, PureRotationDecidesNothing) {
  TwoViews v = makeViews(150, 0, Eigen::Vector3d::Zero(), 4);
  for (size_t i = 0; i < v.prev.size(); ++i) {
    const Eigen::Vector3d r = v.R_cur_prev * Eigen::Vector3d(v.prev[i].x(), v.prev[i].y(), 1.0);
    v.cur[i] = r.head<2>() / r.z();
  }
  for (EgoMotionVerdict x : checkEgoMotion(v.prev, v.cur, v.R_cur_prev, options250()))
    EXPECT_EQ(x, EgoMotionVerdict::kUndecided);
}

// A wrong rotation (gyro and camera disagree) would flag the static scene
// if taken as truth: the check needs the rotation, which is what it uses.
TEST(EgoMotionCheck, NeedsTheRightRotation) {
  const TwoViews v = makeViews(200, 0, Eigen::Vector3d::Zero(), 5);
  const Eigen::Matrix3d wrong = Eigen::AngleAxisd(0.08, Eigen::Vector3d::UnitX()).toRotationMatrix() * v.R_cur_prev;
  int bad_right = 0, bad_wrong = 0;
  for (EgoMotionVerdict x : checkEgoMotion(v.prev, v.cur, v.R_cur_prev, options250()))
    bad_right += x == EgoMotionVerdict::kInconsistent;
  for (EgoMotionVerdict x : checkEgoMotion(v.prev, v.cur, wrong, options250()))
    bad_wrong += x == EgoMotionVerdict::kInconsistent;
  EXPECT_GT(bad_wrong, 3 * bad_right + 10);
}

}  // namespace
}  // namespace e2vins
