#include "e2vins/estimator/rest_initialization.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "e2vins/estimator/alignment.h"

namespace e2vins {

namespace {

Eigen::Vector3d meanSpecificForce(const std::vector<ImuSample>& samples, size_t begin, size_t end) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t i = begin; i < end; ++i) sum += samples[i].acc;
  return sum / static_cast<double>(end - begin);
}

}  // namespace

bool tracksStoodStill(const std::vector<std::vector<Eigen::Vector2d>>& tracks, const RestInitOptions& options) {
  if (static_cast<int>(tracks.size()) < options.min_tracks) return false;
  const double limit = options.max_track_excursion_px460 / 460.0;
  int still = 0;
  for (const std::vector<Eigen::Vector2d>& positions : tracks) {
    double excursion = 0.0;
    for (const Eigen::Vector2d& p : positions) excursion = std::max(excursion, (p - positions.front()).norm());
    if (!positions.empty() && excursion <= limit) ++still;
  }
  return still >= options.min_still_share * static_cast<double>(tracks.size());
}

bool initializeFromRest(const std::vector<ImuSample>& samples, const RestInitOptions& options,
                        RestInitResult* result, std::string* reason) {
  char buf[200];
  if (samples.size() < 4) {
    *reason = "too few IMU samples at rest (" + std::to_string(samples.size()) + ")";
    return false;
  }
  result->span_s = samples.back().t - samples.front().t;
  if (result->span_s < options.min_rest_s) {
    std::snprintf(buf, sizeof(buf), "at rest for %.2f s (< %.2f s)", result->span_s, options.min_rest_s);
    *reason = buf;
    return false;
  }
  const size_t half = samples.size() / 2;
  const Eigen::Vector3d first = meanSpecificForce(samples, 0, half);
  const Eigen::Vector3d second = meanSpecificForce(samples, half, samples.size());
  result->mean_specific_force = meanSpecificForce(samples, 0, samples.size());
  result->half_difference = (second - first).norm();
  // Each half's mean scatters by sigma / sqrt(n / 2) per axis, their
  // difference by sigma * 2 / sqrt(n); sigma from the samples themselves.
  double scatter = 0.0;
  for (const ImuSample& s : samples) scatter += (s.acc - result->mean_specific_force).squaredNorm();
  const double sigma_per_axis = std::sqrt(scatter / (3.0 * static_cast<double>(samples.size() - 1)));
  result->half_difference_limit =
      options.max_half_difference +
      4.0 * std::sqrt(3.0) * sigma_per_axis * 2.0 / std::sqrt(static_cast<double>(samples.size()));
  Eigen::Vector3d rate = Eigen::Vector3d::Zero();
  for (const ImuSample& s : samples) rate += s.gyr;
  rate /= static_cast<double>(samples.size());
  result->gyro_bias = rate;
  const double norm_error = std::abs(result->mean_specific_force.norm() - options.g_norm);
  if (!result->mean_specific_force.allFinite() || !rate.allFinite()) {
    *reason = "non-finite IMU samples at rest";
    return false;
  }
  if (norm_error > options.max_gravity_norm_error) {
    std::snprintf(buf, sizeof(buf), "mean specific force %.2f m/s^2 at rest (expected %.2f +- %.2f)",
                  result->mean_specific_force.norm(), options.g_norm, options.max_gravity_norm_error);
    *reason = buf;
    return false;
  }
  if (result->half_difference > result->half_difference_limit) {
    std::snprintf(buf, sizeof(buf), "specific force changed by %.2f m/s^2 during the rest (> %.2f)",
                  result->half_difference, result->half_difference_limit);
    *reason = buf;
    return false;
  }
  if (rate.norm() > options.max_gyro_rate) {
    std::snprintf(buf, sizeof(buf), "mean rate %.3f rad/s at rest (> %.3f)", rate.norm(), options.max_gyro_rate);
    *reason = buf;
    return false;
  }
  // At rest the specific force is gravity's reaction, "up" in the body frame.
  result->q_wb = Eigen::Quaterniond(gravityAlignedRotation(result->mean_specific_force, Eigen::Matrix3d::Identity()));
  return true;
}

}  // namespace e2vins
