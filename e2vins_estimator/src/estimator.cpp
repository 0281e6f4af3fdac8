#include "e2vins/estimator/estimator.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "e2vins/estimator/pose_manifold.h"
#include "e2vins/estimator/standstill.h"

namespace e2vins {

Estimator::Estimator(const Config& config, const EstimatorOptions& options)
    : config_(config),
      options_(options),
      robust_loss_(new ceres::HuberLoss(1.0)),
      window_(config.window_size + 1),
      features_(config.keyframe_parallax /
                (config.cameras.empty() || !config.cameras[0].model
                     ? 460.0
                     : config.cameras[0].model->focalLength())) {
  if (!config_.use_imu) {
    // Without an IMU the time offset and the extrinsics have nothing to be
    // calibrated against (the stereo extrinsic sets the scale), and there
    // is no gravity to initialize from at rest.
    config_.estimate_td = false;
    config_.estimate_extrinsic = 0;
    config_.init_from_rest = false;
  }
  noise_ = imuNoiseOf(config);
  gravity_ = Eigen::Vector3d(0, 0, config.g_norm);
  loadCalibrationFromConfig();
  latest_.clear();
  features_.setRollingShutter(config.rolling_shutter_readout, std::max(1, config.image_height));
  if (config.stereo()) {
    const Eigen::Matrix3d R_bc0 = config.cameras[0].body_T_cam.block<3, 3>(0, 0);
    const Eigen::Matrix3d R_bc1 = config.cameras[1].body_T_cam.block<3, 3>(0, 0);
    features_.setStereoGate(R_bc1.transpose() * R_bc0, config.stereo_min_disparity / focalLength());
  }
}

Estimator::~Estimator() = default;

std::string unsupportedConfigReason(const Config& config) {
  if (config.use_imu) return "";
  if (!config.stereo())
    return config.source_file + ": imu: 0 with num_of_cam: 1 (monocular visual odometry, no metric scale) is not "
           "supported; set imu: 1 and imu_topic, or num_of_cam: 2 for stereo visual odometry";
  const Eigen::Vector3d baseline =
      config.cameras[1].body_T_cam.block<3, 1>(0, 3) - config.cameras[0].body_T_cam.block<3, 1>(0, 3);
  if (!(baseline.norm() >= 1e-3))
    return config.source_file + ": imu: 0 with two cameras needs body_T_cam0 and body_T_cam1 with a stereo "
           "baseline (the scale comes from it); they are " + std::to_string(baseline.norm()) + " m apart";
  return "";
}

void Estimator::setWeightUpdate(WeightUpdateFn fn) {
  if (!fn) {
    weight_update_ = nullptr;
    return;
  }
  weight_update_ = [fn](const WeightRound& round, std::map<int64_t, FeatureWeightState>* weights) {
    return fn(round.residual_costs, weights);
  };
}

double Estimator::focalLength() const {
  return config_.cameras.empty() || !config_.cameras[0].model ? 460.0
                                                              : config_.cameras[0].model->focalLength();
}

void Estimator::loadCalibrationFromConfig() {
  td_ = config_.td;
  td_block_[0] = td_;
  const Eigen::Matrix4d T = config_.cameras.empty() ? Eigen::Matrix4d::Identity() : config_.cameras[0].body_T_cam;
  writePose(T.block<3, 1>(0, 3), Eigen::Quaterniond(Eigen::Matrix3d(T.block<3, 3>(0, 0))), extrinsic_);
  const Eigen::Matrix4d T1 = config_.stereo() ? config_.cameras[1].body_T_cam : T;
  writePose(T1.block<3, 1>(0, 3), Eigen::Quaterniond(Eigen::Matrix3d(T1.block<3, 3>(0, 0))), extrinsic1_);
}

void Estimator::restart() {
  reset();
  imu_.clear();
  latest_.clear();
  init_gyro_bias_.setZero();
  last_keyframe_ = true;
  imu_noise_scale_ = ImuNoiseScale();  // a replayed stream starts as a fresh estimator would
  loadCalibrationFromConfig();
  visual_origin_p_.setZero();
  visual_origin_q_.setIdentity();
  last_pose_valid_ = resume_valid_ = false;
}

void Estimator::reset() {
  window_.clear();
  initialized_ = false;
  solves_since_init_ = 0;
  reprojection_noise_px_ = -1.0;
  features_.clear();
  weights_.clear();
  prior_.reset();
  gravity_ = Eigen::Vector3d(0, 0, config_.g_norm);
  imu_.forgetCut();
  latest_.invalidate();
}

void Estimator::addImu(const ImuSample& s) {
  if (imu_.add(s)) latest_.propagate(s, gravity_);
}

bool Estimator::appendFrame(const FeatureFrame& frame, double t, EstimatorResult* res) {
  const int slot = window_.append(t);
  if (!config_.use_imu) return appendVisualFrame(slot, frame, res);
  if (slot == 0) {
    imu_.startAt(t);
  } else {
    const int prev = slot - 1;
    std::shared_ptr<ImuPreintegration> interval;
    if (!imu_.cutAt(t, window_.accBias(prev), window_.gyroBias(prev), noise_, &interval))
      res->init_message = "no IMU between frames";
    window_.setPreintegration(slot, interval);
    // The new frame starts where the IMU carries the previous one.
    Eigen::Vector3d pj, vj;
    Eigen::Quaterniond qj;
    interval->predict(window_.position(prev), window_.rotation(prev), window_.velocity(prev), window_.accBias(prev),
                      window_.gyroBias(prev), gravity_, &pj, &qj, &vj);
    window_.setPose(slot, pj, qj);
    window_.setVelocity(slot, vj);
    window_.setBiases(slot, window_.accBias(prev), window_.gyroBias(prev));
  }
  const bool keyframe = features_.addFrame(slot, frame, td_);
  if (slot > 0 && window_.preintegration(slot)) {
    // Two speeds per track, the smaller counts: the tracker's last step, and
    // the step from the previous window frame with the gyroscope's rotation
    // over it taken out (a hand's tremor turns the view by tens of px/s
    // while the camera stands still).
    const ImuPreintegration& interval = *window_.preintegration(slot);
    const Eigen::Vector3d bg = window_.gyroBias(slot - 1);
    const Eigen::Matrix3d R_bc = poseRotation(extrinsic_).toRotationMatrix();
    const Eigen::Matrix3d R_cur_prev = R_bc.transpose() * interval.deltaQ().toRotationMatrix().transpose() * R_bc;
    const double interval_s = t - window_.time(slot - 1);
    std::vector<double> speed_px;
    for (const auto& kv : features_.tracks()) {
      const FeatureTrack& f = kv.second;
      if (f.endFrame() != slot || f.obs.size() < 2) continue;
      const TrackObservation& cur = f.obs.back();
      const Eigen::Vector3d turned = R_cur_prev * f.obs[f.obs.size() - 2].pt;
      const double derotated =
          turned.z() > 0 ? (cur.pt.head<2>() - turned.head<2>() / turned.z()).norm() / interval_s : cur.vel.norm();
      speed_px.push_back(std::min(cur.vel.norm(), derotated) * focalLength());
    }
    window_.setAtRest(slot, isStandstill(interval, bg, speed_px));
  }
  res->at_rest = window_.atRest(slot);
  noteDynamicity(slot);
  return keyframe;
}

void Estimator::noteDynamicity(int slot) {
  for (const auto& kv : features_.tracks()) {
    auto it = weights_.emplace(kv.first, FeatureWeightState()).first;
    if (kv.second.endFrame() == slot) it->second.dynamicity = kv.second.obs.back().dynamicity;
  }
}

// Per frame: add it, initialize (or keep collecting), one solve with its
// weight rounds, failure check, outlier removal, slide, latest state.
EstimatorResult Estimator::processFrame(const FeatureFrame& frame) {
  EstimatorResult res;
  res.t = frame.t;
  res.initialized = initialized_;
  const double t = frame.t + td_;
  if (!std::isfinite(t) || (window_.newest() >= 0 && t <= window_.time(window_.newest()))) {
    res.init_message = "frame time " + std::to_string(frame.t) + " is not after the previous frame; skipped";
    return res;
  }
  dynamicity_may_veto_ = frame.dynamicity_may_veto;
  const bool keyframe = appendFrame(frame, t, &res);
  last_keyframe_ = keyframe;
  res.keyframe = keyframe;
  if (!initialized_ && !(config_.use_imu ? advanceInitialization(frame, keyframe, &res)
                                         : initializeStereo(frame, &res)))
    return res;
  const bool first_solve = solves_since_init_ == 0;

  const int newest = window_.newest();
  pre_solve_p_ = window_.position(newest);
  pre_solve_q_ = window_.rotation(newest);
  features_.triangulate(windowPosesForFeatures());
  optimize(&res);
  const std::map<int64_t, double> errors_px = solvedFeatureErrorsPx();
  std::string reason;
  const bool failed = config_.use_imu ? detectFailure(errors_px, &reason) : detectVisualFailure(&reason);
  if (first_solve && failed) {
    // The full visual-inertial solve is a second estimate of the window: an
    // initialization it would reset is refused instead, which keeps the
    // frames for the next attempt where a reset would start the window over.
    // (It may change the scale a lot and be right: the linear alignment's
    // scale is rough, see InitOptions::max_scale_rel_sigma.)
    res.init_attempt.accepted = false;
    res.init_attempt.diagnostics.refused_at = "first_solve";
    res.init_attempt.message = "refused by its first solve: " + reason;
    res.init_message = res.init_attempt.message;
    res.initialized = false;
    refuseInitialization();
    slideBeforeInitialization(keyframe);
    return res;
  }
  if (failed) {
    reset();
    if (last_pose_valid_) {
      resume_valid_ = true;
      resume_p_ = last_pose_p_;
      resume_q_ = last_pose_q_;
    }
    res.initialized = false;
    res.pose_valid = false;
    res.reset_reason = reason;
    return res;
  }
  features_.removeBadDepths();
  updateReprojectionNoise(errors_px);
  if (config_.dynamicity_mode == DynamicityMode::kOff) removeReprojectionOutliers(errors_px);
  if (config_.stereo()) removeStereoMismatches();
  if (!config_.use_imu) noteVisualState();
  res.initialized = true;
  res.pose_valid = true;
  res.pose.t = frame.t;
  res.pose.p = window_.position(newest);
  res.pose.q = window_.rotation(newest);
  last_pose_valid_ = true;
  resume_valid_ = false;  // the window was moved there (or never lost)
  last_pose_p_ = res.pose.p;
  last_pose_q_ = res.pose.q;
  res.velocity = window_.velocity(newest);
  res.imu_noise_sigma_scale = imu_noise_scale_.sigma();
  res.td = td_;
  const auto slide_start = std::chrono::steady_clock::now();
  slideWindow(keyframe);
  res.marginalization_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - slide_start).count();
  updateLatestState();
  return res;
}

}  // namespace e2vins
