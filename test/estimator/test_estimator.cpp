// End-to-end: the sliding-window estimator on a synthetic sequence (analytic
// motion, ring of landmarks, noisy IMU and pixels) initializes, tracks the
// truth and estimates the biases.
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/SVD>

#include "analytic_motion.h"
#include "e2vins/common/config.h"
#include "e2vins/estimator/estimator.h"
#include "e2vins/estimator/feature_manager.h"

using namespace e2vins;
using e2vins_test::AnalyticMotion;

namespace {

struct Sequence {
  Config config;
  std::vector<Eigen::Vector3d> landmarks;
  Eigen::Matrix3d R_bc;
  Eigen::Vector3d t_bc{0.05, 0.0, 0.02};
  Eigen::Vector3d ba{0.05, -0.03, 0.02}, bg{0.01, -0.005, 0.008};
};

Sequence makeSequence() {
  Sequence s;
  s.R_bc << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  PinholeCamera::Params cam;
  cam.width = 752;
  cam.height = 480;
  cam.fx = cam.fy = 376;
  cam.cx = 376;
  cam.cy = 240;
  CameraConfig cc;
  cc.model = std::make_shared<PinholeCamera>(cam);
  cc.body_T_cam.block<3, 3>(0, 0) = s.R_bc;
  cc.body_T_cam.block<3, 1>(0, 3) = s.t_bc;
  s.config.cameras = {cc};
  s.config.image_width = 752;
  s.config.image_height = 480;
  s.config.acc_n = 0.02;
  s.config.gyr_n = 0.002;
  s.config.acc_w = 1e-4;
  s.config.gyr_w = 1e-5;
  s.config.max_solver_time = 10.0;  // iterations bound the solve, not the clock
  s.config.max_num_iterations = 8;
  s.config.dynamicity_mode = DynamicityMode::kOff;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI), rad(6.0, 12.0), z(-3.0, 3.0);
  for (int k = 0; k < 800; ++k) {
    const double a = ang(rng), r = rad(rng);
    s.landmarks.emplace_back(r * std::cos(a), r * std::sin(a), z(rng));
  }
  return s;
}

double alignedRmse(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt) {
  Eigen::Vector3d me = Eigen::Vector3d::Zero(), mg = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < est.size(); ++k) { me += est[k]; mg += gt[k]; }
  me /= est.size();
  mg /= gt.size();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (size_t k = 0; k < est.size(); ++k) C += (gt[k] - mg) * (est[k] - me).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  double sum = 0;
  for (size_t k = 0; k < est.size(); ++k) sum += (R * (est[k] - me) + mg - gt[k]).squaredNorm();
  return std::sqrt(sum / est.size());
}

}  // namespace

TEST(Estimator, TracksSyntheticSequence) {
  const Sequence seq = makeSequence();
  const AnalyticMotion motion;
  EstimatorOptions opts;
  opts.deterministic = true;
  Estimator est(seq.config, opts);
  std::mt19937 rng(9);
  std::normal_distribution<double> unit(0.0, 1.0);
  const double imu_dt = 1.0 / 200.0, duration = 16.0;
  const int imu_per_frame = std::getenv("E2VINS_TEST_IMU_PER_FRAME") ? std::atoi(std::getenv("E2VINS_TEST_IMU_PER_FRAME")) : 10;  // 20 Hz frames
  const double pixel_sigma = std::getenv("E2VINS_TEST_CLEAN") ? 0.0 : 0.5 / 376.0;
  std::vector<Eigen::Vector3d> est_p, gt_p;
  double init_time = -1;
  int resets = 0;
  for (int k = 0; k * imu_dt <= duration; ++k) {
    const double t = k * imu_dt;
    const bool clean = std::getenv("E2VINS_TEST_CLEAN") != nullptr;
    ImuSample m = clean ? motion.imu(t) : motion.imu(t, seq.ba, seq.bg);
    for (int i = 0; i < 3 && !clean; ++i) {
      m.acc[i] += unit(rng) * seq.config.acc_n / std::sqrt(imu_dt);
      m.gyr[i] += unit(rng) * seq.config.gyr_n / std::sqrt(imu_dt);
    }
    est.addImu(m);
    if (k % imu_per_frame != 0) continue;
    const auto st = motion.at(t);
    FeatureFrame frame;
    frame.t = t;
    for (size_t id = 0; id < seq.landmarks.size(); ++id) {
      const Eigen::Vector3d P_b = st.q.conjugate() * (seq.landmarks[id] - st.p);
      const Eigen::Vector3d P_c = seq.R_bc.transpose() * (P_b - seq.t_bc);
      if (P_c.z() < 0.5) continue;
      const double x = P_c.x() / P_c.z(), y = P_c.y() / P_c.z();
      if (std::abs(x) > 0.95 || std::abs(y) > 0.6) continue;
      FeatureObservation o;
      o.id = static_cast<int64_t>(id);
      o.x = x + pixel_sigma * unit(rng);
      o.y = y + pixel_sigma * unit(rng);
      o.u = 376 * o.x + 376;
      o.v = 376 * o.y + 240;
      frame.features.push_back(o);
    }
    const EstimatorResult r = est.processFrame(frame);
    if (!r.reset_reason.empty()) {
      ++resets;
      ADD_FAILURE() << "reset at t=" << t << ": " << r.reset_reason;
    }
    if (r.pose_valid) {
      if (init_time < 0) {
        init_time = t;
        if (std::getenv("E2VINS_TEST_VERBOSE")) {
          const auto w = est.windowPoses();
          const double t0 = w.front().t, t1 = w.back().t;
          std::printf("init window %.2f..%.2f: est dist %.3f true dist %.3f\n", t0, t1,
                      (w.back().p - w.front().p).norm(), (motion.at(t1).p - motion.at(t0).p).norm());
        }
      }
      est_p.push_back(r.pose.p);
      gt_p.push_back(st.p);
      if (std::getenv("E2VINS_TEST_VERBOSE") && (est_p.size() % 20 == 0 || est_p.size() < 30)) {
        std::printf("|v| est %.3f true %.3f  z est-true %.3f\n", r.velocity.norm(), st.v.norm(), r.pose.p.z() - est_p.front().z() - (st.p.z() - gt_p.front().z()));
        std::printf("t=%.2f rmse so far %.4f ba=(%.3f %.3f %.3f) bg=(%.4f %.4f %.4f) solve %.1f ms feats %d kf %d\n", t,
                    alignedRmse(est_p, gt_p), est.latestAccBias().x(), est.latestAccBias().y(),
                    est.latestAccBias().z(), est.latestGyroBias().x(), est.latestGyroBias().y(),
                    est.latestGyroBias().z(), r.solve_ms, r.features, r.keyframe);
      }
      EXPECT_LT(r.features, 400);
    }
  }
  ASSERT_GE(init_time, 0.0) << "never initialized";
  EXPECT_LT(init_time, 3.0);
  EXPECT_EQ(resets, 0);
  ASSERT_GT(est_p.size(), 200u);
  double length = 0;
  for (size_t k = 1; k < gt_p.size(); ++k) length += (gt_p[k] - gt_p[k - 1]).norm();
  const double rmse = alignedRmse(est_p, gt_p);
  RecordProperty("ate_rmse_m", std::to_string(rmse));
  std::printf("init at %.2f s, %zu poses, path %.1f m, ATE RMSE %.4f m (%.3f %%)\n", init_time,
              est_p.size(), length, rmse, 100 * rmse / length);
  if (std::getenv("E2VINS_TEST_VERBOSE")) {
    const size_t half = est_p.size() / 2;
    std::vector<Eigen::Vector3d> e2(est_p.begin() + half, est_p.end()), g2(gt_p.begin() + half, gt_p.end());
    std::printf("second half RMSE %.4f m\n", alignedRmse(e2, g2));
    std::vector<Eigen::Vector3d> e3(est_p.begin(), est_p.begin() + 40), g3(gt_p.begin(), gt_p.begin() + 40);
    std::printf("first 40 RMSE %.4f m\n", alignedRmse(e3, g3));
  }
  EXPECT_LT(rmse, 0.01 * length);
  EXPECT_LT((est.latestGyroBias() - seq.bg).norm(), 0.003);
  EXPECT_LT((est.latestAccBias() - seq.ba).norm(), 0.1);
  // Landmarks in the world agree with the truth after the same alignment
  // would be applied; here only check they exist and are finite.
  const auto lms = est.landmarks();
  EXPECT_GT(lms.size(), 50u);
  for (const auto& kv : lms) EXPECT_TRUE(kv.second.allFinite());
}

TEST(FeatureManager, TriangulatesExactObservations) {
  FeatureManager fm(10.0 / 376.0);
  WindowPoses poses;
  poses.R_bc << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  poses.t_bc = Eigen::Vector3d(0.05, 0, 0.02);
  const Eigen::Vector3d P_w(8.0, 1.0, 0.5);
  for (int k = 0; k < 4; ++k) {
    poses.p.emplace_back(0.0, 0.3 * k, 0.05 * k);
    poses.q.emplace_back(Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d P_c =
        poses.R_bc.transpose() * (poses.q[k].conjugate() * (P_w - poses.p[k]) - poses.t_bc);
    FeatureFrame f;
    FeatureObservation o;
    o.id = 42;
    o.x = P_c.x() / P_c.z();
    o.y = P_c.y() / P_c.z();
    f.features.push_back(o);
    fm.addFrame(k, f, 0.0);
  }
  fm.triangulate(poses);
  const FeatureTrack& tr = fm.tracks().at(42);
  ASSERT_GT(tr.inv_depth, 0.0);
  EXPECT_LT((FeatureManager::worldPoint(tr, poses) - P_w).norm(), 1e-9);
  // Dropping the oldest re-anchors at slot 1 with the same world point.
  fm.removeOldest(poses);
  WindowPoses shifted = poses;
  shifted.p.erase(shifted.p.begin());
  shifted.q.erase(shifted.q.begin());
  EXPECT_EQ(fm.tracks().at(42).start_frame, 0);
  EXPECT_LT((FeatureManager::worldPoint(fm.tracks().at(42), shifted) - P_w).norm(), 1e-9);
}

TEST(FeatureManager, KeyframeByParallax) {
  FeatureManager fm(10.0 / 376.0);
  auto frameWithShift = [](double shift) {
    FeatureFrame f;
    for (int id = 0; id < 50; ++id) {
      FeatureObservation o;
      o.id = id;
      o.x = -0.5 + 0.02 * id + shift;
      o.y = 0.1;
      f.features.push_back(o);
    }
    return f;
  };
  EXPECT_TRUE(fm.addFrame(0, frameWithShift(0.0), 0));
  EXPECT_TRUE(fm.addFrame(1, frameWithShift(0.001), 0));
  // Slots 0->1 moved 0.001 (0.4 px): slot 2 says "not a keyframe".
  EXPECT_FALSE(fm.addFrame(2, frameWithShift(0.002), 0));
  FeatureManager fm2(10.0 / 376.0);
  fm2.addFrame(0, frameWithShift(0.0), 0);
  fm2.addFrame(1, frameWithShift(0.05), 0);  // ~19 px
  EXPECT_TRUE(fm2.addFrame(2, frameWithShift(0.06), 0));
}
