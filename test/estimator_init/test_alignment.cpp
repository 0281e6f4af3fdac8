// Visual-inertial alignment pieces on exact (noise-free) visual poses.
#include <gtest/gtest.h>

#include "e2vins/estimator/alignment.h"
#include "synthetic_window.h"

namespace e2vins::test {
namespace {

std::vector<std::shared_ptr<ImuPreintegration>> preintegrationsOf(const SyntheticWindow& w) {
  std::vector<std::shared_ptr<ImuPreintegration>> pre;
  for (const InitFrame& f : w.frames) pre.push_back(f.preintegration);
  return pre;
}

// An arbitrary frame S standing in for the SfM frame.
const Eigen::Matrix3d kRsw =
    Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();

TEST(GyroBias, RecoversTrueBiasFromExactRotations) {
  WindowSpec spec;
  const SyntheticWindow w = makeWindow(spec);
  std::vector<Eigen::Quaterniond> q_sb;
  for (const TruthState& s : w.truth) q_sb.emplace_back(kRsw * s.R);
  auto pre = preintegrationsOf(w);
  Eigen::Vector3d bg;
  std::string reason;
  ASSERT_TRUE(solveGyroBias(q_sb, pre, &bg, &reason)) << reason;
  const double first_error = (bg - spec.gyro_bias).norm();
  for (size_t k = 1; k < pre.size(); ++k) pre[k]->repropagate(pre[k]->linearizedBa(), bg);
  ASSERT_TRUE(solveGyroBias(q_sb, pre, &bg, &reason)) << reason;
  const double second_error = (bg - spec.gyro_bias).norm();
  EXPECT_LT(first_error, 1e-3);
  EXPECT_LT(second_error, 1e-5) << "bias " << bg.transpose();
}

TEST(GyroBias, RejectsMismatchedInput) {
  std::vector<Eigen::Quaterniond> q_sb(3, Eigen::Quaterniond::Identity());
  std::vector<std::shared_ptr<ImuPreintegration>> pre(2);
  Eigen::Vector3d bg;
  std::string reason;
  EXPECT_FALSE(solveGyroBias(q_sb, pre, &bg, &reason));
  EXPECT_FALSE(reason.empty());
}

TEST(LinearAlignment, RecoversScaleVelocityAndGravity) {
  WindowSpec spec;
  const SyntheticWindow w = makeWindow(spec);
  auto pre = preintegrationsOf(w);
  for (size_t k = 1; k < pre.size(); ++k) pre[k]->repropagate(Eigen::Vector3d::Zero(), spec.gyro_bias);
  const double true_scale = 2.5;  // metres per SfM unit
  std::vector<Eigen::Quaterniond> q_sb;
  std::vector<Eigen::Vector3d> p_sc;
  const Eigen::Vector3d origin = w.truth[0].p + w.truth[0].R * w.t_bc;
  for (const TruthState& s : w.truth) {
    q_sb.emplace_back(kRsw * s.R);
    p_sc.push_back(kRsw * (s.p + s.R * w.t_bc - origin) / true_scale);
  }
  LinearAlignment result;
  std::string reason;
  ASSERT_TRUE(alignVisualInertial(q_sb, p_sc, pre, w.t_bc, 9.81, 0.5, &result, &reason)) << reason;
  EXPECT_NEAR(result.scale / true_scale, 1.0, 2e-3);
  const Eigen::Vector3d g_true = kRsw * w.gravity;
  EXPECT_NEAR(result.gravity_s.norm(), 9.81, 1e-9);
  EXPECT_LT(std::acos(std::min(1.0, result.gravity_s.normalized().dot(g_true.normalized()))) * 180 / M_PI, 0.1);
  for (size_t k = 0; k < w.truth.size(); ++k)
    EXPECT_LT((result.v_s[k] - kRsw * w.truth[k].v).norm(), 0.01) << "frame " << k;
}

TEST(LinearAlignment, RejectsStaticWindow) {
  // No motion at all: scale is unobservable.
  WindowSpec spec;
  const SyntheticWindow w = makeWindow(spec);
  auto pre = preintegrationsOf(w);
  std::vector<Eigen::Quaterniond> q_sb(w.truth.size(), Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> p_sc(w.truth.size(), Eigen::Vector3d::Zero());
  LinearAlignment result;
  std::string reason;
  EXPECT_FALSE(alignVisualInertial(q_sb, p_sc, pre, w.t_bc, 9.81, 0.5, &result, &reason));
  EXPECT_NE(reason.find("alignment"), std::string::npos) << reason;
}

TEST(GravityAlignedRotation, MapsGravityUpAndZeroesYaw) {
  const Eigen::Vector3d g_s = kRsw * Eigen::Vector3d(0, 0, 9.81);
  const Eigen::Matrix3d R_sb0 =
      kRsw * Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d R_ws = gravityAlignedRotation(g_s, R_sb0);
  EXPECT_LT((R_ws * g_s.normalized() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  const Eigen::Matrix3d R_wb0 = R_ws * R_sb0;
  EXPECT_NEAR(std::atan2(R_wb0(1, 0), R_wb0(0, 0)), 0.0, 1e-12);
  // Pitch survives the alignment.
  EXPECT_NEAR(std::asin(-R_wb0(2, 0)), 0.2, 1e-9);
}

}  // namespace
}  // namespace e2vins::test
