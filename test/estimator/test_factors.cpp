#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "analytic_motion.h"
#include "e2vins/estimator/bias_prior_factor.h"
#include "e2vins/estimator/imu_factor.h"
#include "e2vins/estimator/pose_manifold.h"
#include "e2vins/estimator/reprojection_factor.h"
#include "e2vins/estimator/so3.h"
#include "e2vins/estimator/stereo_reprojection_factor.h"
#include "numeric_jacobian.h"

using namespace e2vins;
using e2vins_test::AnalyticMotion;

namespace {

std::vector<double> poseBlock(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  std::vector<double> x(7);
  writePose(p, q, x.data());
  return x;
}

Eigen::Quaterniond randomRotation(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  return so3::exp(Eigen::Vector3d(n(rng), n(rng), n(rng)));
}

Eigen::Vector3d randomVector(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  return Eigen::Vector3d(n(rng), n(rng), n(rng));
}

}  // namespace

TEST(PoseManifold, PlusMinusAreConsistent) {
  PoseManifold manifold;
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const auto x = poseBlock(randomVector(rng, 2.0), randomRotation(rng, 1.0));
    Eigen::Matrix<double, 6, 1> d;
    d.head<3>() = randomVector(rng, 1.0);
    d.tail<3>() = randomVector(rng, 0.5);
    double y[7], back[6], y2[7];
    manifold.Plus(x.data(), d.data(), y);
    manifold.Minus(y, x.data(), back);
    EXPECT_LT((Eigen::Map<Eigen::Matrix<double, 6, 1>>(back) - d).norm(), 1e-12);
    manifold.Plus(x.data(), back, y2);
    for (int i = 0; i < 7; ++i) EXPECT_NEAR(y[i], y2[i], 1e-12);
    EXPECT_NEAR(Eigen::Map<Eigen::Vector4d>(y + 3).norm(), 1.0, 1e-12);
  }
  // Zero increment is the identity; Minus of a point with itself is zero.
  const auto x = poseBlock(Eigen::Vector3d(1, 2, 3), randomRotation(rng, 1.0));
  double zero[6] = {0, 0, 0, 0, 0, 0}, y[7], d[6];
  manifold.Plus(x.data(), zero, y);
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(y[i], x[i], 1e-15);
  manifold.Minus(x.data(), x.data(), d);
  for (double v : d) EXPECT_NEAR(v, 0.0, 1e-15);
}

TEST(ImuFactor, JacobiansMatchNumericDifferentiation) {
  const AnalyticMotion motion;
  std::mt19937 rng(11);
  PoseManifold pose_manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&pose_manifold, nullptr, &pose_manifold,
                                                         nullptr};
  for (int trial = 0; trial < 5; ++trial) {
    const double t0 = 0.3 * trial, t1 = t0 + 0.1 + 0.05 * trial;
    const Eigen::Vector3d ba_lin = randomVector(rng, 0.05), bg_lin = randomVector(rng, 0.005);
    auto pre = std::make_shared<ImuPreintegration>(motion.imu(t0), ba_lin, bg_lin, ImuNoise());
    for (int k = 1; k <= 40; ++k) pre->push(motion.imu(t0 + (t1 - t0) * k / 40));
    ImuFactor factor(pre, motion.gravity());
    // States near the truth, biases away from the linearization point.
    const auto si = motion.at(t0), sj = motion.at(t1);
    std::vector<std::vector<double>> blocks = {
        poseBlock(si.p + randomVector(rng, 0.1), si.q * randomRotation(rng, 0.1)),
        std::vector<double>(9), poseBlock(sj.p + randomVector(rng, 0.1), sj.q * randomRotation(rng, 0.1)),
        std::vector<double>(9)};
    for (int s : {1, 3}) {
      const auto& st = s == 1 ? si : sj;
      const Eigen::Vector3d v = st.v + randomVector(rng, 0.1);
      const Eigen::Vector3d ba = ba_lin + randomVector(rng, 0.02);
      const Eigen::Vector3d bg = bg_lin + randomVector(rng, 0.002);
      for (int i = 0; i < 3; ++i) {
        blocks[s][i] = v[i];
        blocks[s][3 + i] = ba[i];
        blocks[s][6 + i] = bg[i];
      }
    }
    const auto ana = e2vins_test::analyticTangentJacobians(factor, blocks, manifolds);
    const auto num = e2vins_test::numericTangentJacobians(factor, blocks, manifolds);
    EXPECT_LT(e2vins_test::jacobianRelativeError(ana, num), 1e-6) << "trial " << trial;
  }
}

TEST(ImuFactor, ResidualIsSmallAtTruth) {
  const AnalyticMotion motion;
  auto pre = std::make_shared<ImuPreintegration>(motion.imu(0.0), Eigen::Vector3d::Zero(),
                                                 Eigen::Vector3d::Zero(), ImuNoise());
  for (int k = 1; k <= 100; ++k) pre->push(motion.imu(k * 0.001));
  ImuFactor factor(pre, motion.gravity());
  const auto si = motion.at(0.0), sj = motion.at(0.1);
  auto pi = poseBlock(si.p, si.q), pj = poseBlock(sj.p, sj.q);
  std::vector<double> sbi(9, 0.0), sbj(9, 0.0);
  for (int i = 0; i < 3; ++i) { sbi[i] = si.v[i]; sbj[i] = sj.v[i]; }
  const double* params[] = {pi.data(), sbi.data(), pj.data(), sbj.data()};
  Eigen::Matrix<double, 15, 1> r;
  ASSERT_TRUE(factor.Evaluate(params, r.data(), nullptr));
  // Whitened: well under one sigma of the (noise-free) measurement.
  EXPECT_LT(r.norm(), 0.1);
}

class ReprojectionFactorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(5);
    const Eigen::Quaterniond q_bc(Eigen::Matrix3d((Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished()));
    ex_ = poseBlock(Eigen::Vector3d(0.05, -0.02, 0.01), q_bc * randomRotation(rng, 0.05));
    const Eigen::Vector3d p_i(0, 0, 0), p_j(0.4, 0.2, -0.1);
    const Eigen::Quaterniond q_i = randomRotation(rng, 0.3);
    const Eigen::Quaterniond q_j = q_i * randomRotation(rng, 0.2);
    pose_i_ = poseBlock(p_i, q_i);
    pose_j_ = poseBlock(p_j, q_j);
    // A landmark 5 m in front of camera i.
    pt_i_ = Eigen::Vector3d(0.1, -0.05, 1.0);
    inv_depth_ = {1.0 / 5.0};
    // Observation: true projection plus a little noise, so r != 0.
    const Eigen::Vector3d P_w = q_i * (poseRotation(ex_.data()) * (pt_i_ * 5.0) + posePosition(ex_.data())) + p_i;
    const Eigen::Vector3d P_c =
        poseRotation(ex_.data()).conjugate() * (q_j.conjugate() * (P_w - p_j) - posePosition(ex_.data()));
    pt_j_ = P_c / P_c.z() + Eigen::Vector3d(0.003, -0.002, 0.0);
  }
  std::vector<double> pose_i_, pose_j_, ex_, inv_depth_;
  Eigen::Vector3d pt_i_, pt_j_;
  PoseManifold pose_manifold_;
};

TEST_F(ReprojectionFactorTest, JacobiansMatchNumericDifferentiation) {
  double weight = 0.7;
  ReprojectionFactor factor(pt_i_, pt_j_, 460.0 / 1.5, &weight);
  const std::vector<std::vector<double>> blocks = {pose_i_, pose_j_, ex_, inv_depth_};
  const std::vector<const ceres::Manifold*> manifolds = {&pose_manifold_, &pose_manifold_,
                                                         &pose_manifold_, nullptr};
  const auto ana = e2vins_test::analyticTangentJacobians(factor, blocks, manifolds);
  const auto num = e2vins_test::numericTangentJacobians(factor, blocks, manifolds);
  EXPECT_LT(e2vins_test::jacobianRelativeError(ana, num), 1e-6);
}

TEST_F(ReprojectionFactorTest, WeightIsReadAtEvaluationTime) {
  double weight = 1.0;
  ReprojectionFactor factor(pt_i_, pt_j_, 300.0, &weight);
  const double* params[] = {pose_i_.data(), pose_j_.data(), ex_.data(), inv_depth_.data()};
  Eigen::Vector2d r1, r2;
  factor.Evaluate(params, r1.data(), nullptr);
  weight = 0.25;
  factor.Evaluate(params, r2.data(), nullptr);
  EXPECT_GT(r1.norm(), 0.1);
  EXPECT_LT((r2 - 0.25 * r1).norm(), 1e-12);
  // Without noise the residual would vanish; with it, it is the scaled offset.
  EXPECT_NEAR(r1.x(), -300.0 * 0.003, 1e-9);
}

TEST_F(ReprojectionFactorTest, TdVariantJacobiansMatchNumericDifferentiation) {
  ReprojectionObservation obs;
  obs.pt_i = pt_i_;
  obs.pt_j = pt_j_;
  obs.vel_i = Eigen::Vector2d(0.3, -0.2);
  obs.vel_j = Eigen::Vector2d(-0.1, 0.4);
  obs.td_i = 0.001;
  obs.td_j = -0.002;
  double weight = 0.9;
  ReprojectionTdFactor factor(obs, 460.0 / 1.5, &weight);
  const std::vector<std::vector<double>> blocks = {pose_i_, pose_j_, ex_, inv_depth_, {0.004}};
  const std::vector<const ceres::Manifold*> manifolds = {&pose_manifold_, &pose_manifold_,
                                                         &pose_manifold_, nullptr, nullptr};
  const auto ana = e2vins_test::analyticTangentJacobians(factor, blocks, manifolds);
  const auto num = e2vins_test::numericTangentJacobians(factor, blocks, manifolds);
  EXPECT_LT(e2vins_test::jacobianRelativeError(ana, num), 1e-6);
  EXPECT_GT(ana[4].norm(), 1.0);  // td really matters here
}

TEST_F(ReprojectionFactorTest, ZeroInverseDepthFailsInsteadOfInf) {
  ReprojectionFactor factor(pt_i_, pt_j_, 300.0);
  std::vector<double> zero = {0.0};
  const double* params[] = {pose_i_.data(), pose_j_.data(), ex_.data(), zero.data()};
  Eigen::Vector2d r;
  EXPECT_FALSE(factor.Evaluate(params, r.data(), nullptr));
}

// A stereo rig: cam1 0.1 m along cam0's x axis, slightly rotated; the same
// landmark as ReprojectionFactorTest seen by cam1 in frame j and in frame i.
class StereoFactorTest : public ReprojectionFactorTest {
 protected:
  void SetUp() override {
    ReprojectionFactorTest::SetUp();
    std::mt19937 rng(8);
    const Eigen::Quaterniond q_bc0 = poseRotation(ex_.data());
    const Eigen::Vector3d t_bc0 = posePosition(ex_.data());
    ex1_ = poseBlock(t_bc0 + q_bc0 * Eigen::Vector3d(0.1, 0.0, 0.0), q_bc0 * randomRotation(rng, 0.02));
    const Eigen::Vector3d P_b = q_bc0 * (pt_i_ * 5.0) + t_bc0;
    right_i_ = cam1Point(P_b);
    const Eigen::Vector3d P_w = poseRotation(pose_i_.data()) * P_b + posePosition(pose_i_.data());
    right_j_ = cam1Point(poseRotation(pose_j_.data()).conjugate() * (P_w - posePosition(pose_j_.data())));
  }
  // Normalized cam1 point of a body-frame point.
  Eigen::Vector3d cam1Point(const Eigen::Vector3d& P_b) const {
    const Eigen::Vector3d P_c1 = poseRotation(ex1_.data()).conjugate() * (P_b - posePosition(ex1_.data()));
    return P_c1 / P_c1.z();
  }
  std::vector<double> ex1_;
  Eigen::Vector3d right_i_, right_j_;
};

TEST_F(StereoFactorTest, ResidualsVanishAtTheTrueDepthOnly) {
  StereoReprojectionFactor other_frame(pt_i_, right_j_, 300.0);
  StereoSameFrameFactor same_frame(pt_i_, right_i_, 300.0);
  const double* params[] = {pose_i_.data(), pose_j_.data(), ex_.data(), ex1_.data(), inv_depth_.data()};
  const double* same_params[] = {ex_.data(), ex1_.data(), inv_depth_.data()};
  Eigen::Vector2d r;
  ASSERT_TRUE(other_frame.Evaluate(params, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-9);
  ASSERT_TRUE(same_frame.Evaluate(same_params, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-9);
  // At 4 m instead of 5 m the baseline shows as disparity: about
  // sqrt_info * b * (1/4 - 1/5) = 300 * 0.1 * 0.05 = 1.5 on the x axis.
  std::vector<double> wrong_depth = {1.0 / 4.0};
  const double* wrong[] = {ex_.data(), ex1_.data(), wrong_depth.data()};
  ASSERT_TRUE(same_frame.Evaluate(wrong, r.data(), nullptr));
  EXPECT_NEAR(std::abs(r.x()), 1.5, 0.3);
}

TEST_F(StereoFactorTest, JacobiansMatchNumericDifferentiation) {
  // Observations off the truth so that the residual is not zero.
  const Eigen::Vector3d noise(0.002, -0.003, 0.0);
  StereoReprojectionFactor other_frame(pt_i_, right_j_ + noise, 460.0 / 1.5);
  const std::vector<const ceres::Manifold*> five = {&pose_manifold_, &pose_manifold_, &pose_manifold_,
                                                    &pose_manifold_, nullptr};
  const std::vector<std::vector<double>> blocks = {pose_i_, pose_j_, ex_, ex1_, inv_depth_};
  auto ana = e2vins_test::analyticTangentJacobians(other_frame, blocks, five);
  auto num = e2vins_test::numericTangentJacobians(other_frame, blocks, five);
  EXPECT_LT(e2vins_test::jacobianRelativeError(ana, num), 1e-6);
  for (const auto& J : ana) EXPECT_GT(J.norm(), 1e-3);  // every block matters

  StereoSameFrameFactor same_frame(pt_i_, right_i_ + noise, 460.0 / 1.5);
  const std::vector<const ceres::Manifold*> three = {&pose_manifold_, &pose_manifold_, nullptr};
  const std::vector<std::vector<double>> same_blocks = {ex_, ex1_, inv_depth_};
  ana = e2vins_test::analyticTangentJacobians(same_frame, same_blocks, three);
  num = e2vins_test::numericTangentJacobians(same_frame, same_blocks, three);
  EXPECT_LT(e2vins_test::jacobianRelativeError(ana, num), 1e-6);
  for (const auto& J : ana) EXPECT_GT(J.norm(), 1e-3);
}

TEST_F(StereoFactorTest, ZeroInverseDepthFailsInsteadOfInf) {
  std::vector<double> zero = {0.0};
  StereoSameFrameFactor same_frame(pt_i_, right_i_, 300.0);
  const double* params[] = {ex_.data(), ex1_.data(), zero.data()};
  Eigen::Vector2d r;
  EXPECT_FALSE(same_frame.Evaluate(params, r.data(), nullptr));
}

TEST(BiasPriorFactor, WhitensTheBiasOffsetsAndIgnoresVelocity) {
  const Eigen::Vector3d ba0(0.01, -0.02, 0.03), bg0(0.001, 0.002, -0.003);
  BiasPriorFactor factor(ba0, bg0);
  std::vector<double> sb = {1.0, -2.0, 3.0, 0.01, -0.02, 0.03, 0.001, 0.002, -0.003};
  const double* params[] = {sb.data()};
  Eigen::Matrix<double, 6, 1> r;
  ASSERT_TRUE(factor.Evaluate(params, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-15);  // at its centre, whatever the velocity
  sb[4] += 0.05;  // ba_y
  sb[8] -= 0.02;  // bg_z
  ASSERT_TRUE(factor.Evaluate(params, r.data(), nullptr));
  EXPECT_NEAR(r[1], 0.05 / BiasPriorFactor::kAccSigma, 1e-12);
  EXPECT_NEAR(r[5], -0.02 / BiasPriorFactor::kGyroSigma, 1e-12);
  EXPECT_NEAR(r.norm(), std::hypot(r[1], r[5]), 1e-12);
  const std::vector<std::vector<double>> blocks = {sb};
  const std::vector<const ceres::Manifold*> manifolds = {nullptr};
  const auto ana = e2vins_test::analyticTangentJacobians(factor, blocks, manifolds);
  const auto num = e2vins_test::numericTangentJacobians(factor, blocks, manifolds);
  EXPECT_LT(e2vins_test::jacobianRelativeError(ana, num), 1e-6);
  EXPECT_EQ(ana[0].leftCols(3).cwiseAbs().maxCoeff(), 0.0);
}

// The window's gauge: a yaw rotation and a shift of every pose and velocity
// change no residual (gravity stays vertical, inverse depths are anchored in
// their frames); a pitch does change the IMU residual, so the gauge has four
// directions, which the estimator holds fixed after each solve.
TEST(Gauge, YawAndPositionOfTheWholeWindowLeaveResidualsUnchanged) {
  const AnalyticMotion motion;
  auto pre = std::make_shared<ImuPreintegration>(motion.imu(0.2), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                                 ImuNoise());
  for (int k = 1; k <= 40; ++k) pre->push(motion.imu(0.2 + 0.1 * k / 40));
  ImuFactor imu(pre, motion.gravity());
  std::mt19937 rng(3);
  const auto si = motion.at(0.2), sj = motion.at(0.3);
  struct Window {
    std::vector<double> pose_i, sb_i, pose_j, sb_j;
  };
  Window w{poseBlock(si.p + randomVector(rng, 0.05), si.q * randomRotation(rng, 0.02)), std::vector<double>(9, 0.0),
           poseBlock(sj.p + randomVector(rng, 0.05), sj.q * randomRotation(rng, 0.02)), std::vector<double>(9, 0.0)};
  for (int i = 0; i < 3; ++i) {
    w.sb_i[i] = si.v[i] + 0.05;
    w.sb_j[i] = sj.v[i] - 0.03;
  }
  const Eigen::Quaterniond q_bc(Eigen::Matrix3d((Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished()));
  std::vector<double> ex = poseBlock(Eigen::Vector3d(0.05, -0.02, 0.01), q_bc), inv_depth = {0.2};
  ReprojectionFactor reprojection(Eigen::Vector3d(0.1, -0.05, 1.0), Eigen::Vector3d(0.12, -0.04, 1.0), 300.0);

  auto residuals = [&](const Window& x) {
    Eigen::Matrix<double, 17, 1> r;
    const double* imu_params[] = {x.pose_i.data(), x.sb_i.data(), x.pose_j.data(), x.sb_j.data()};
    const double* vis_params[] = {x.pose_i.data(), x.pose_j.data(), ex.data(), inv_depth.data()};
    EXPECT_TRUE(imu.Evaluate(imu_params, r.data(), nullptr));
    EXPECT_TRUE(reprojection.Evaluate(vis_params, r.data() + 15, nullptr));
    return r;
  };
  auto moved = [](const Window& x, const Eigen::Quaterniond& R, const Eigen::Vector3d& t) {
    Window y = x;
    for (auto* pose : {&y.pose_i, &y.pose_j})
      writePose(R * posePosition(pose->data()) + t, R * poseRotation(pose->data()), pose->data());
    for (auto* sb : {&y.sb_i, &y.sb_j}) {
      const Eigen::Vector3d v = R * Eigen::Map<const Eigen::Vector3d>(sb->data());
      for (int i = 0; i < 3; ++i) (*sb)[i] = v[i];
    }
    return y;
  };
  const Eigen::Matrix<double, 17, 1> r0 = residuals(w);
  ASSERT_GT(r0.norm(), 0.1);
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  const Eigen::Matrix<double, 17, 1> r_gauge = residuals(moved(w, yaw, Eigen::Vector3d(3.0, -2.0, 0.5)));
  EXPECT_LT((r_gauge - r0).norm(), 1e-8 * r0.norm());
  const Eigen::Quaterniond pitch(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()));
  const Eigen::Matrix<double, 17, 1> r_pitch = residuals(moved(w, pitch, Eigen::Vector3d::Zero()));
  EXPECT_GT((r_pitch.head<15>() - r0.head<15>()).norm(), 1.0);
}
