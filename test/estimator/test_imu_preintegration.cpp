#include <random>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "analytic_motion.h"
#include "e2vins/estimator/imu_preintegration.h"
#include "e2vins/estimator/so3.h"

using e2vins::ImuNoise;
using e2vins::ImuPreintegration;
using e2vins_test::AnalyticMotion;

namespace {

ImuPreintegration integrate(const AnalyticMotion& m, double t0, double t1, double rate,
                            const Eigen::Vector3d& ba = Eigen::Vector3d::Zero(),
                            const Eigen::Vector3d& bg = Eigen::Vector3d::Zero(),
                            const Eigen::Vector3d& true_ba = Eigen::Vector3d::Zero(),
                            const Eigen::Vector3d& true_bg = Eigen::Vector3d::Zero()) {
  ImuPreintegration pre(m.imu(t0, true_ba, true_bg), ba, bg, ImuNoise());
  const int n = static_cast<int>(std::round((t1 - t0) * rate));
  for (int k = 1; k <= n; ++k) pre.push(m.imu(t0 + (t1 - t0) * k / n, true_ba, true_bg));
  return pre;
}

struct DeltaErrors {
  double p, v, q;
};

DeltaErrors errorsAgainstTruth(const AnalyticMotion& m, const ImuPreintegration& pre, double t0,
                               double t1) {
  const auto si = m.at(t0), sj = m.at(t1);
  const double T = t1 - t0;
  const Eigen::Matrix3d Ri_T = si.q.toRotationMatrix().transpose();
  const Eigen::Vector3d dp = Ri_T * (sj.p - si.p - si.v * T + 0.5 * m.gravity() * T * T);
  const Eigen::Vector3d dv = Ri_T * (sj.v - si.v + m.gravity() * T);
  const Eigen::Quaterniond dq = si.q.conjugate() * sj.q;
  return {(pre.deltaP() - dp).norm(), (pre.deltaV() - dv).norm(),
          e2vins::so3::log(pre.deltaQ().conjugate() * dq).norm()};
}

}  // namespace

TEST(ImuPreintegration, MatchesAnalyticMotionOverThreeSeconds) {
  const AnalyticMotion m;
  const auto pre = integrate(m, 0.5, 3.5, 1000.0);
  EXPECT_NEAR(pre.sumDt(), 3.0, 1e-12);
  const DeltaErrors e = errorsAgainstTruth(m, pre, 0.5, 3.5);
  RecordProperty("dp_err_1kHz", std::to_string(e.p));
  EXPECT_LT(e.p, 2e-4);  // metres over 3 s
  EXPECT_LT(e.v, 2e-4);
  EXPECT_LT(e.q, 1e-5);
}

TEST(ImuPreintegration, MidpointErrorIsSecondOrderInStep) {
  const AnalyticMotion m;
  const DeltaErrors coarse = errorsAgainstTruth(m, integrate(m, 0.0, 5.0, 100.0), 0.0, 5.0);
  const DeltaErrors fine = errorsAgainstTruth(m, integrate(m, 0.0, 5.0, 400.0), 0.0, 5.0);
  // 4x smaller step -> ~16x smaller error for a second-order rule.
  EXPECT_GT(coarse.p / fine.p, 10.0);
  EXPECT_GT(coarse.v / fine.v, 10.0);
  EXPECT_GT(coarse.q / fine.q, 10.0);
}

TEST(ImuPreintegration, KnownBiasIsRemovedWhenLinearizedAtIt) {
  const AnalyticMotion m;
  const Eigen::Vector3d ba(0.1, -0.2, 0.15), bg(0.01, 0.02, -0.015);
  const auto pre = integrate(m, 1.0, 3.0, 1000.0, ba, bg, ba, bg);
  const DeltaErrors e = errorsAgainstTruth(m, pre, 1.0, 3.0);
  EXPECT_LT(e.p, 2e-4);
  EXPECT_LT(e.v, 2e-4);
  EXPECT_LT(e.q, 1e-5);
}

TEST(ImuPreintegration, BiasJacobiansMatchFiniteDifferencesOfRepropagation) {
  const AnalyticMotion m;
  const Eigen::Vector3d ba0(0.05, -0.02, 0.03), bg0(0.003, -0.004, 0.002);
  ImuPreintegration pre = integrate(m, 0.0, 2.0, 200.0, ba0, bg0);
  const auto J = pre.jacobian();
  const double h = 1e-5;
  double worst = 0;
  for (int c = 0; c < 6; ++c) {
    Eigen::Vector3d dba = Eigen::Vector3d::Zero(), dbg = Eigen::Vector3d::Zero();
    (c < 3 ? dba : dbg)(c % 3) = h;
    ImuPreintegration plus = pre, minus = pre;
    plus.repropagate(ba0 + dba, bg0 + dbg);
    minus.repropagate(ba0 - dba, bg0 - dbg);
    const Eigen::Vector3d num_p = (plus.deltaP() - minus.deltaP()) / (2 * h);
    const Eigen::Vector3d num_v = (plus.deltaV() - minus.deltaV()) / (2 * h);
    const Eigen::Vector3d num_q =
        e2vins::so3::log(minus.deltaQ().conjugate() * plus.deltaQ()) / (2 * h);
    const int col = c < 3 ? e2vins::kBa + c : e2vins::kBg + c - 3;
    const Eigen::Vector3d ana_p = J.block<3, 1>(e2vins::kP, col);
    const Eigen::Vector3d ana_v = J.block<3, 1>(e2vins::kV, col);
    const Eigen::Vector3d ana_q = J.block<3, 1>(e2vins::kQ, col);
    const double scale = std::max(1.0, std::max(num_p.norm(), num_v.norm()));
    worst = std::max(worst, (ana_p - num_p).norm() / scale);
    worst = std::max(worst, (ana_v - num_v).norm() / scale);
    worst = std::max(worst, (ana_q - num_q).norm() / std::max(1.0, num_q.norm()));
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(ImuPreintegration, BiasCorrectionApproximatesRepropagationToSecondOrder) {
  const AnalyticMotion m;
  const ImuPreintegration pre = integrate(m, 0.0, 1.0, 200.0);
  const Eigen::Vector3d ba(0.02, -0.03, 0.01), bg(0.002, 0.001, -0.003);
  // Error of the first-order correction against a full repropagation.
  auto errors = [&](double s) {
    ImuPreintegration re = pre;
    re.repropagate(s * ba, s * bg);
    return Eigen::Vector3d(
        (pre.correctedDeltaP(s * ba, s * bg) - re.deltaP()).norm(),
        (pre.correctedDeltaV(s * ba, s * bg) - re.deltaV()).norm(),
        e2vins::so3::log(pre.correctedDeltaQ(s * bg).conjugate() * re.deltaQ()).norm());
  };
  ImuPreintegration re = pre;
  re.repropagate(ba, bg);
  const double uncorrected_p = (pre.deltaP() - re.deltaP()).norm();
  const Eigen::Vector3d e1 = errors(1.0), e_half = errors(0.5);
  EXPECT_LT(e1.x(), 0.01 * uncorrected_p);
  for (int k = 0; k < 3; ++k) {
    // Halving the bias change quarters the error of a first-order model.
    EXPECT_GT(e1[k] / e_half[k], 3.5) << "component " << k;
    EXPECT_LT(e1[k] / e_half[k], 4.5) << "component " << k;
  }
}

TEST(ImuPreintegration, CovarianceIsPositiveDefiniteAndGrows) {
  const AnalyticMotion m;
  ImuPreintegration pre(m.imu(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoise());
  double last_trace = 0;
  for (int k = 1; k <= 400; ++k) {
    pre.push(m.imu(k * 0.005));
    const auto& P = pre.covariance();
    EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    const double trace = P.trace();
    EXPECT_GT(trace, last_trace);
    last_trace = trace;
    if (k % 100 == 0) {
      Eigen::SelfAdjointEigenSolver<ImuPreintegration::Matrix15> es(P);
      EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "at step " << k;
    }
  }
}

// Monte Carlo: the propagated covariance of dv and dtheta matches the spread
// of deltas integrated from noisy samples (per-sample std = density/sqrt(dt)).
TEST(ImuPreintegration, CovarianceMatchesMonteCarlo) {
  const AnalyticMotion m;
  ImuNoise noise;
  noise.acc_n = 0.2;
  noise.gyr_n = 0.02;
  noise.acc_w = noise.gyr_w = 0.0;
  const double rate = 100.0, T = 1.0, dt = 1.0 / rate;
  const int n = static_cast<int>(T * rate);
  ImuPreintegration nominal(m.imu(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), noise);
  for (int k = 1; k <= n; ++k) nominal.push(m.imu(k * dt));

  std::mt19937 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  const int runs = 400;
  Eigen::Matrix<double, 6, 6> sample_cov = Eigen::Matrix<double, 6, 6>::Zero();
  for (int run = 0; run < runs; ++run) {
    auto noisy = [&](double t) {
      e2vins::ImuSample s = m.imu(t);
      for (int i = 0; i < 3; ++i) {
        s.acc[i] += unit(rng) * noise.acc_n / std::sqrt(dt);
        s.gyr[i] += unit(rng) * noise.gyr_n / std::sqrt(dt);
      }
      return s;
    };
    ImuPreintegration pre(noisy(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), noise);
    for (int k = 1; k <= n; ++k) pre.push(noisy(k * dt));
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = e2vins::so3::log(nominal.deltaQ().conjugate() * pre.deltaQ());
    e.tail<3>() = pre.deltaV() - nominal.deltaV();
    sample_cov += e * e.transpose() / runs;
  }
  const auto& P = nominal.covariance();
  const double var_q = P.block<3, 3>(e2vins::kQ, e2vins::kQ).trace();
  const double var_v = P.block<3, 3>(e2vins::kV, e2vins::kV).trace();
  const double ratio_q = sample_cov.topLeftCorner(3, 3).trace() / var_q;
  const double ratio_v = sample_cov.bottomRightCorner(3, 3).trace() / var_v;
  EXPECT_NEAR(ratio_q, 1.0, 0.2);
  EXPECT_NEAR(ratio_v, 1.0, 0.2);
}

TEST(ImuPreintegration, RejectsBackwardsAndNonFiniteSamples) {
  const AnalyticMotion m;
  ImuPreintegration pre(m.imu(1.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoise());
  EXPECT_TRUE(pre.push(m.imu(1.01)));
  EXPECT_FALSE(pre.push(m.imu(1.0)));
  e2vins::ImuSample bad = m.imu(1.02);
  bad.acc.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(pre.push(bad));
  EXPECT_TRUE(pre.push(m.imu(1.01)));  // duplicate time: ignored, not an error
  EXPECT_EQ(pre.samples().size(), 2u);
  EXPECT_TRUE(pre.deltaP().allFinite());
}

TEST(ImuPreintegration, ResidualIsZeroAtTruthAndPredictInvertsIt) {
  const AnalyticMotion m;
  const auto pre = integrate(m, 0.0, 1.0, 1000.0);
  const auto si = m.at(0.0), sj = m.at(1.0);
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  const auto r = pre.residual(si.p, si.q, si.v, z, z, sj.p, sj.q, sj.v, z, z, m.gravity());
  EXPECT_LT(r.norm(), 1e-4);
  Eigen::Vector3d pj, vj;
  Eigen::Quaterniond qj;
  pre.predict(si.p, si.q, si.v, z, z, m.gravity(), &pj, &qj, &vj);
  const auto r2 = pre.residual(si.p, si.q, si.v, z, z, pj, qj, vj, z, z, m.gravity());
  EXPECT_LT(r2.norm(), 1e-10);
}

// VINS-Fusion's per-sample values at a fixed rate are the densities
// n * sqrt(dt / 2) (white noise: the step averages two samples) and
// w * sqrt(dt) (bias walk: a step moves the bias by w * dt).
TEST(ImuPreintegration, PerSampleNoiseEqualsItsDensityAtTheSampleRate) {
  const AnalyticMotion m;
  const double dt = 1.0 / 200.0;
  ImuNoise per_sample;
  per_sample.acc_n = 0.1;
  per_sample.gyr_n = 0.01;
  per_sample.acc_w = 0.001;
  per_sample.gyr_w = 1e-4;
  per_sample.per_sample = true;
  ImuNoise density;
  density.acc_n = per_sample.acc_n * std::sqrt(dt / 2);
  density.gyr_n = per_sample.gyr_n * std::sqrt(dt / 2);
  density.acc_w = per_sample.acc_w * std::sqrt(dt);
  density.gyr_w = per_sample.gyr_w * std::sqrt(dt);
  ImuPreintegration a(m.imu(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), per_sample);
  ImuPreintegration b(m.imu(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), density);
  for (int k = 1; k <= 40; ++k) {
    a.push(m.imu(k * dt));
    b.push(m.imu(k * dt));
  }
  const double scale = b.covariance().cwiseAbs().maxCoeff();
  EXPECT_LT((a.covariance() - b.covariance()).cwiseAbs().maxCoeff(), 1e-9 * scale);
  // The same per-sample values at twice the rate carry more information per
  // second (VINS-Fusion's model), unlike a density.
  ImuPreintegration fast(m.imu(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), per_sample);
  for (int k = 1; k <= 80; ++k) fast.push(m.imu(k * dt / 2));
  EXPECT_LT(fast.covariance()(e2vins::kV, e2vins::kV), 0.6 * a.covariance()(e2vins::kV, e2vins::kV));
}

TEST(ImuPreintegration, ConfigNoiseKeepsItsConvention) {
  e2vins::Config config;
  config.acc_n = 0.3;
  config.gyr_w = 2e-5;
  config.imu_noise_convention = e2vins::ImuNoiseConvention::kContinuous;
  ImuNoise noise = e2vins::imuNoiseOf(config);
  EXPECT_EQ(noise.acc_n, 0.3);
  EXPECT_EQ(noise.gyr_w, 2e-5);
  EXPECT_FALSE(noise.per_sample);
  config.imu_noise_convention = e2vins::ImuNoiseConvention::kPerSample;
  EXPECT_TRUE(e2vins::imuNoiseOf(config).per_sample);
}
