// Initialization from rest: gravity's direction and the gyroscope bias from
// the IMU of a camera standing still, and what is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "e2vins/estimator/rest_initialization.h"

namespace e2vins {
namespace {

struct RestImu {
  Eigen::Quaterniond q_wb;
  Eigen::Vector3d acc_bias{0.03, -0.02, 0.01}, gyro_bias{0.004, -0.006, 0.002};
  double acc_sigma = 0.5, gyro_sigma = 0.02;  // per 200 Hz sample
  // World acceleration added from t = 0.6 s on (a braking car's change of deceleration).
  Eigen::Vector3d late_acceleration = Eigen::Vector3d::Zero();
};

std::vector<ImuSample> restSamples(const RestImu& r, double seconds, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<ImuSample> samples;
  for (int k = 0; k * 0.005 <= seconds; ++k) {
    ImuSample s;
    s.t = 100.0 + 0.005 * k;
    const Eigen::Vector3d a = s.t - 100.0 >= 0.6 ? r.late_acceleration : Eigen::Vector3d::Zero();
    s.acc = r.q_wb.conjugate() * (a + Eigen::Vector3d(0, 0, 9.81)) + r.acc_bias;
    s.gyr = r.gyro_bias;
    for (int i = 0; i < 3; ++i) {
      s.acc[i] += r.acc_sigma * unit(rng);
      s.gyr[i] += r.gyro_sigma * unit(rng);
    }
    samples.push_back(s);
  }
  return samples;
}

double tiltErrorDeg(const Eigen::Quaterniond& estimated, const Eigen::Quaterniond& truth) {
  const Eigen::Vector3d up_est = estimated.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true = truth.conjugate() * Eigen::Vector3d::UnitZ();
  return std::acos(std::min(1.0, up_est.dot(up_true))) * 180.0 / M_PI;
}

TEST(RestInitialization, GravityDirectionAndGyroBiasFromAStillImu) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> angle(-0.6, 0.6), yaw(-M_PI, M_PI);
    RestImu r;
    r.q_wb = Eigen::AngleAxisd(yaw(rng), Eigen::Vector3d::UnitZ()) *
             Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitY()) *
             Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX());
    RestInitResult result;
    std::string reason;
    ASSERT_TRUE(initializeFromRest(restSamples(r, 1.2, seed), RestInitOptions(), &result, &reason)) << reason;
    // 241 samples: the mean's sigma is 0.5 / sqrt(241) m/s^2 (0.19 deg of tilt) plus the bias (0.2 deg).
    EXPECT_LT(tiltErrorDeg(result.q_wb, r.q_wb), 1.0) << "seed " << seed;
    EXPECT_LT((result.gyro_bias - r.gyro_bias).norm(), 5 * 0.02 / std::sqrt(241.0) * std::sqrt(3.0));
    // The world's yaw is the body's: the body's x axis has no y component in the world.
    const Eigen::Vector3d x_w = result.q_wb * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(std::atan2(x_w.y(), x_w.x()), 0.0, 1e-9);
    EXPECT_NEAR((result.q_wb * result.mean_specific_force).normalized().z(), 1.0, 1e-12);
  }
}

TEST(RestInitialization, RefusesWhatIsNotARest) {
  RestImu r;
  r.q_wb = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  RestInitResult result;
  std::string reason;
  EXPECT_FALSE(initializeFromRest(restSamples(r, 0.5, 1), RestInitOptions(), &result, &reason));
  EXPECT_NE(reason.find("at rest for 0.50 s"), std::string::npos) << reason;

  RestImu braking = r;  // the deceleration changes by 1.5 m/s^2 halfway: not at rest
  braking.late_acceleration = Eigen::Vector3d(1.5, 0.0, 0.0);
  EXPECT_FALSE(initializeFromRest(restSamples(braking, 1.2, 2), RestInitOptions(), &result, &reason));
  EXPECT_NE(reason.find("specific force changed"), std::string::npos) << reason;

  RestImu wrong_scale = r;  // an accelerometer in g instead of m/s^2
  wrong_scale.acc_sigma = 0.01;
  std::vector<ImuSample> in_g = restSamples(wrong_scale, 1.2, 3);
  for (ImuSample& s : in_g) s.acc /= 9.81;
  EXPECT_FALSE(initializeFromRest(in_g, RestInitOptions(), &result, &reason));
  EXPECT_NE(reason.find("mean specific force 1.00"), std::string::npos) << reason;

  RestImu turning = r;
  turning.gyro_bias = Eigen::Vector3d(0.0, 0.0, 0.3);
  EXPECT_FALSE(initializeFromRest(restSamples(turning, 1.2, 4), RestInitOptions(), &result, &reason));
  EXPECT_NE(reason.find("mean rate 0.30"), std::string::npos) << reason;

  EXPECT_FALSE(initializeFromRest({}, RestInitOptions(), &result, &reason));
}

// Positions of a track over 1 s at 10 Hz (normalized, focal 460): a
// tremor-like oscillation of the given amplitude plus a steady drift.
std::vector<Eigen::Vector2d> trackPositions(double tremor_px, double drift_px_per_s, double phase) {
  std::vector<Eigen::Vector2d> positions;
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.1 * k;
    const double px = tremor_px * std::sin(2 * M_PI * 7.0 * t + phase) + drift_px_per_s * t;
    positions.emplace_back(0.1 + px / 460.0, -0.05 + 0.5 * px / 460.0);
  }
  return positions;
}

TEST(RestInitialization, TracksStandStillThroughTremorButNotThroughADrift) {
  const RestInitOptions options;
  std::vector<std::vector<Eigen::Vector2d>> tremor, drifting, mixed;
  for (int i = 0; i < 20; ++i) {
    tremor.push_back(trackPositions(1.0, 0.0, 0.3 * i));   // fast (44 px/s) but never more than 2.2 px away
    drifting.push_back(trackPositions(0.0, 6.0, 0.0));     // slow (6 px/s) but 6.7 px away after 1 s
    mixed.push_back(i < 12 ? trackPositions(0.0, 40.0, 0.0) : trackPositions(0.2, 0.0, 0.0));  // traffic on 60 %
  }
  EXPECT_TRUE(tracksStoodStill(tremor, options));
  EXPECT_FALSE(tracksStoodStill(drifting, options));
  EXPECT_FALSE(tracksStoodStill(mixed, options));
  mixed.resize(16);  // 12 moving and 4 still: still below half
  EXPECT_FALSE(tracksStoodStill(mixed, options));
  std::vector<std::vector<Eigen::Vector2d>> crossing(mixed.begin(), mixed.begin() + 8);  // 8 moving
  for (int i = 0; i < 10; ++i) crossing.push_back(trackPositions(0.2, 0.0, 0.0));     // 10 still: more than half
  EXPECT_TRUE(tracksStoodStill(crossing, options));
  EXPECT_FALSE(tracksStoodStill(std::vector<std::vector<Eigen::Vector2d>>(tremor.begin(), tremor.begin() + 5), options));
}

}  // namespace
}  // namespace e2vins
