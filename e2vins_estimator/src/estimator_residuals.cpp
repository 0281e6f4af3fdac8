// The estimator's window problem: the residual blocks of the prior, the IMU
// intervals, the standstill frames and the weighted reprojections, listed
// once for the solve and for the marginalization of the oldest frame.
#include <algorithm>

#include "e2vins/estimator/bias_prior_factor.h"
#include "e2vins/estimator/estimator.h"
#include "e2vins/estimator/imu_factor.h"
#include "e2vins/estimator/reprojection_factor.h"
#include "e2vins/estimator/standstill.h"
#include "e2vins/estimator/stereo_reprojection_factor.h"
#include "e2vins/estimator/weighted_loss.h"
#include "e2vins/estimator/window_residuals.h"

namespace e2vins {
namespace {

// IMU factors over longer gaps are not trusted (bias walk dominates).
constexpr double kMaxImuInterval = 10.0;
// Re-integrate an interval when the bias estimate moved this far from its
// linearization point (first-order correction no longer accurate).
constexpr double kRepropagateAccBias = 0.1;   // m/s^2
constexpr double kRepropagateGyroBias = 0.01; // rad/s
// Pixel noise of the visual residuals.
constexpr double kPixelSigma = 1.5;
// Velocity (m/s) of a window frame at a detected standstill.
constexpr double kStandstillVelocitySigma = 0.02;

bool imuIntervalUsable(const std::shared_ptr<ImuPreintegration>& pre) {
  return pre && pre->sumDt() > 0 && pre->sumDt() <= kMaxImuInterval;
}

// The first and the k-th observation of a track, with what the td factor needs.
ReprojectionObservation observationPair(const FeatureTrack& f, size_t k) {
  ReprojectionObservation o;
  o.pt_i = f.obs[0].pt;
  o.pt_j = f.obs[k].pt;
  o.vel_i = f.obs[0].vel;
  o.vel_j = f.obs[k].vel;
  o.td_i = f.obs[0].td;
  o.td_j = f.obs[k].td;
  return o;
}

}  // namespace

std::vector<VisualResidual> visualResiduals(FeatureTrack& f, const VisualBlocks& b, FactorStore* store) {
  std::vector<VisualResidual> out;
  const int i = f.start_frame;
  for (size_t k = 1; k < f.obs.size(); ++k) {
    double* pose_j = b.poses[i + static_cast<int>(k)];
    if (b.td) {
      out.push_back({store->keep(new ReprojectionTdFactor(observationPair(f, k), b.sqrt_info)),
                     {b.poses[i], pose_j, b.extrinsic0, &f.inv_depth, b.td}});
    } else {
      out.push_back({store->keep(new ReprojectionFactor(f.obs[0].pt, f.obs[k].pt, b.sqrt_info)),
                     {b.poses[i], pose_j, b.extrinsic0, &f.inv_depth}});
    }
  }
  if (!b.extrinsic1) return out;
  // The stereo terms leave td out: both images share one stamp.
  for (size_t k = 0; k < f.obs.size(); ++k) {
    if (!f.obs[k].has_right) continue;
    if (k == 0) {
      out.push_back({store->keep(new StereoSameFrameFactor(f.obs[0].pt, f.obs[0].pt_right, b.sqrt_info)),
                     {b.extrinsic0, b.extrinsic1, &f.inv_depth}, 0});
    } else {
      out.push_back({store->keep(new StereoReprojectionFactor(f.obs[0].pt, f.obs[k].pt_right, b.sqrt_info)),
                     {b.poses[i], b.poses[i + static_cast<int>(k)], b.extrinsic0, b.extrinsic1, &f.inv_depth},
                     static_cast<int>(k)});
    }
  }
  return out;
}

VisualBlocks Estimator::visualBlocks(bool with_td) {
  VisualBlocks b;
  for (int k = 0; k < window_.capacity(); ++k) b.poses.push_back(window_.poseBlock(k));
  b.extrinsic0 = extrinsic_;
  b.extrinsic1 = config_.stereo() ? extrinsic1_ : nullptr;
  b.td = with_td ? td_block_ : nullptr;
  b.sqrt_info = focalLength() / kPixelSigma;
  return b;
}

void Estimator::relinearizeImu() {
  for (int k = 1; k <= window_.newest(); ++k) {
    const auto& pre = window_.preintegration(k);
    if (!imuIntervalUsable(pre)) continue;
    const Eigen::Map<const Eigen::Vector3d> ba = window_.accBias(k - 1), bg = window_.gyroBias(k - 1);
    if ((ba - pre->linearizedBa()).norm() > kRepropagateAccBias ||
        (bg - pre->linearizedBg()).norm() > kRepropagateGyroBias)
      pre->repropagate(ba, bg);
  }
}

WindowResiduals Estimator::windowResiduals(ResidualScope scope, FactorStore* store) {
  using Kind = WindowResidual::Kind;
  const bool oldest_only = scope == ResidualScope::kOldestFrame;
  const int newest = window_.newest();
  WindowResiduals out;
  if (prior_) {
    out.residuals.push_back(
        {Kind::kMarginalizationPrior, store->keep(new MarginalizationFactor(prior_)), nullptr, prior_->blocks, nullptr});
  } else if (config_.use_imu) {
    // Until the first marginalization, the biases start at the initialization's.
    out.residuals.push_back({Kind::kBiasPrior,
                             store->keep(new BiasPriorFactor(Eigen::Vector3d::Zero(), init_gyro_bias_)),
                             nullptr,
                             {window_.speedBiasBlock(0)},
                             nullptr});
  }
  const int last_interval = oldest_only ? std::min(1, newest) : newest;
  for (int k = 1; k <= last_interval; ++k) {
    const auto& pre = window_.preintegration(k);
    if (!imuIntervalUsable(pre)) continue;
    out.residuals.push_back({Kind::kImu,
                             store->keep(new ImuFactor(pre, gravity_, imu_noise_scale_.variance())),
                             nullptr,
                             {window_.poseBlock(k - 1), window_.speedBiasBlock(k - 1), window_.poseBlock(k),
                              window_.speedBiasBlock(k)},
                             nullptr});
  }
  // A frame seen at a standstill has no velocity: movers crossing the view
  // cannot drag the window while the IMU and the static tracks agree. (The
  // prior keeps no such term: the frame leaving was solved with it.)
  if (!oldest_only && config_.use_imu) {
    for (int k = 0; k <= newest; ++k)
      if (window_.atRest(k))
        out.residuals.push_back({Kind::kZeroVelocity, store->keep(new ZeroVelocityFactor(kStandstillVelocitySigma)),
                                 nullptr, {window_.speedBiasBlock(k)}, nullptr});
  }
  const VisualBlocks blocks = visualBlocks(config_.estimate_td);
  for (auto& kv : features_.tracks()) {
    FeatureTrack& f = kv.second;
    if (!features_.usable(f, windowSize()) || f.inv_depth <= 0) continue;
    if (oldest_only && f.start_frame != 0) continue;
    const double* weight = &weights_[f.id].weight;
    // Dynamic points are never baked into the prior.
    if (oldest_only && *weight < config_.margin_weight_thresh) continue;
    out.inverse_depths.push_back(&f.inv_depth);
    ceres::LossFunction* loss = store->keep(new WeightedLoss(robust_loss_.get(), weight));
    for (const VisualResidual& r : visualResiduals(f, blocks, store))
      out.residuals.push_back({Kind::kVisual, r.cost, loss, r.blocks, &f.inv_depth});
  }
  return out;
}

}  // namespace e2vins
