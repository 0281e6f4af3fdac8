#include "e2vins/estimator/estimator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <ceres/ceres.h>

#include "e2vins/estimator/bias_prior_factor.h"
#include "e2vins/estimator/imu_consistency.h"
#include "e2vins/estimator/imu_factor.h"
#include "e2vins/estimator/imu_noise_scale.h"
#include "e2vins/estimator/initialization.h"
#include "e2vins/estimator/pose_manifold.h"
#include "e2vins/estimator/reprojection_factor.h"
#include "e2vins/estimator/so3.h"
#include "e2vins/estimator/rest_initialization.h"
#include "e2vins/estimator/standstill.h"
#include "e2vins/estimator/stereo_reprojection_factor.h"
#include "e2vins/estimator/weighted_loss.h"

namespace e2vins {

// Where the visual residuals of a track find their parameter blocks.
struct VisualBlocks {
  std::vector<double*> poses;     // window slots
  double* extrinsic0 = nullptr;
  double* extrinsic1 = nullptr;   // null: mono
  double* td = nullptr;           // null: td not estimated
  double sqrt_info = 1.0;
};

namespace {

// Failure thresholds (DESIGN.md §3 "failure detection").
constexpr double kMaxAccBias = 2.5;      // m/s^2
constexpr double kMaxGyroBias = 1.0;     // rad/s
constexpr double kMaxPositionJump = 2.0; // m between IMU prediction and solve
// Vision correcting the IMU prediction by more than this means they disagree:
// a gyro fault, not motion (normal corrections stay below a few degrees).
constexpr double kMaxRotationJump = 15.0 * M_PI / 180.0;
constexpr int kMinTrackedFeatures = 5;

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
// IMU factors over longer gaps are not trusted (bias walk dominates).
constexpr double kMaxImuInterval = 10.0;
// Re-integrate an interval when the bias estimate moved this far from its
// linearization point (first-order correction no longer accurate).
constexpr double kRepropagateAccBias = 0.1;   // m/s^2
constexpr double kRepropagateGyroBias = 0.01; // rad/s
// Frames solved after initialization before extrinsic / td may move.
constexpr int kCalibrationSettleSolves = 30;
// Pixel noise of the visual residuals.
constexpr double kPixelSigma = 1.5;
// Before initialization the window keeps frames at least this far apart
// (s): a longer window makes the metric scale and gravity observable from
// forward driving, whose accelerations are small over one second.
constexpr double kInitFrameSpacing = 0.2;
// Velocity (m/s) of a window frame at a detected standstill.
constexpr double kStandstillVelocitySigma = 0.02;
// The first solve after initialization is repeated until the IMU noise
// correction moves the variance by less than this factor, at most this often.
constexpr double kImuNoiseSettledStep = 1.5;
constexpr int kImuNoiseSettleSolves = 6;
// Later, every this many frames: the noise changes slowly, the fit costs
// about a solve's evaluation.
constexpr int kImuNoiseUpdateEvery = 3;
// Longest window (s) an initialization attempt uses.
constexpr double kMaxInitWindowSpan = 4.0;
// Iterations of the first solve after initialization, which pulls the
// linear alignment's states to the full visual-inertial optimum (once).
constexpr int kInitRefineIterations = 30;

// After each solve, features whose mean reprojection error exceeds this
// (pixels) are dropped from the window (mode off only: with dynamicity
// weights, large residuals are what the weights judge). The same limit marks
// a feature as not fitting the solved states for the IMU-vs-vision check.
constexpr double kOutlierReprojectionPx = 3.0;
// With a noisier camera the limits are this many times the typical mean
// error instead: at 2 px pixel noise the typical feature is off by 2.5 px,
// and a fixed 3 px limit dropped a third of the static features and read
// the rest as the IMU contradicting vision (resets with a perfect IMU).
constexpr double kOutlierNoiseMultiple = 2.5;
// Features weighted below kMisfitMinWeight are left out of the IMU-vs-vision
// misfit check while the others are at least kMisfitMinWeightedShare of all.
constexpr double kMisfitMinWeight = 0.5;
constexpr double kMisfitMinWeightedShare = 0.5;
// Weight of one frame's median in the slow noise estimate (~1 s at 10 Hz).
constexpr double kNoiseEstimateRate = 0.1;

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

ImuSample lerp(const ImuSample& a, const ImuSample& b, double t) {
  ImuSample s;
  s.t = t;
  const double span = b.t - a.t;
  const double u = span > 0 ? (t - a.t) / span : 0.0;
  s.acc = (1 - u) * a.acc + u * b.acc;
  s.gyr = (1 - u) * a.gyr + u * b.gyr;
  return s;
}

// Keeps the cost functions and losses of one problem (or one
// marginalization) alive; Ceres does not own them.
struct FactorStore {
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  ceres::CostFunction* keep(ceres::CostFunction* c) {
    costs.emplace_back(c);
    return c;
  }
  ceres::LossFunction* keep(ceres::LossFunction* l) {
    losses.emplace_back(l);
    return l;
  }
};

struct VisualResidual {
  ceres::CostFunction* cost;
  std::vector<double*> blocks;
  int right_obs = -1;  // stereo terms: the observation whose cam1 point this is
};

// The reprojection residuals of one track: cam0 of every later frame against
// the anchor, and in stereo cam1 of every frame the matcher found it in. One
// list serves the solve, the marginalization and the weights' residual costs.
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

}  // namespace

struct Estimator::Slot {
  double t = 0.0;
  bool at_rest = false;  // the camera stood still at this frame (standstill.h)
  double pose[7] = {0, 0, 0, 0, 0, 0, 1};
  double speedbias[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  std::shared_ptr<ImuPreintegration> pre;  // from the previous slot to this one
};

Estimator::Estimator(const Config& config, const EstimatorOptions& options)
    : config_(config),
      options_(options),
      robust_loss_(new ceres::HuberLoss(1.0)),
      slots_(config.window_size + 1),
      features_(config.keyframe_parallax /
                (config.cameras.empty() || !config.cameras[0].model
                     ? 460.0
                     : config.cameras[0].model->focalLength())) {
  noise_ = imuNoiseOf(config);
  gravity_ = Eigen::Vector3d(0, 0, config.g_norm);
  loadCalibrationFromConfig();
  clearLatestState();
  features_.setRollingShutter(config.rolling_shutter_readout, std::max(1, config.image_height));
  if (config.stereo()) {
    const Eigen::Matrix3d R_bc0 = config.cameras[0].body_T_cam.block<3, 3>(0, 0);
    const Eigen::Matrix3d R_bc1 = config.cameras[1].body_T_cam.block<3, 3>(0, 0);
    features_.setStereoGate(R_bc1.transpose() * R_bc0, config.stereo_min_disparity / focalLength());
  }
}

Estimator::~Estimator() = default;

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

VisualBlocks Estimator::visualBlocks(bool with_td) {
  VisualBlocks b;
  for (Slot& s : slots_) b.poses.push_back(s.pose);
  b.extrinsic0 = extrinsic_;
  b.extrinsic1 = config_.stereo() ? extrinsic1_ : nullptr;
  b.td = with_td ? td_block_ : nullptr;
  b.sqrt_info = focalLength() / kPixelSigma;
  return b;
}

void Estimator::clearLatestState() {
  latest_t_ = 0.0;
  latest_p_.setZero();
  latest_v_.setZero();
  latest_ba_.setZero();
  latest_bg_.setZero();
  latest_q_.setIdentity();
  latest_imu_ = ImuSample();
  latest_valid_ = false;
}

void Estimator::restart() {
  reset();
  imu_.clear();
  boundary_ = ImuSample();
  last_imu_t_ = -1e300;
  clearLatestState();
  init_gyro_bias_.setZero();
  last_keyframe_ = true;
  imu_noise_scale_ = ImuNoiseScale();  // a replayed stream starts as a fresh estimator would
  loadCalibrationFromConfig();
}

void Estimator::reset() {
  for (Slot& s : slots_) s = Slot();
  frame_count_ = -1;
  initialized_ = false;
  solves_since_init_ = 0;
  reprojection_noise_px_ = -1.0;
  features_.clear();
  weights_.clear();
  prior_.reset();
  gravity_ = Eigen::Vector3d(0, 0, config_.g_norm);
  have_boundary_ = false;
  latest_valid_ = false;
  imu_rest_check_.restart();
}

// ---------------------------------------------------------------- IMU input

void Estimator::addImu(const ImuSample& s) {
  if (!std::isfinite(s.t) || !s.acc.allFinite() || !s.gyr.allFinite() || s.t <= last_imu_t_) {
    ++dropped_imu_;
    return;
  }
  last_imu_t_ = s.t;
  imu_.push_back(s);
  propagateLatest(s);
}

// Midpoint step of the latest state (world frame).
void Estimator::propagateLatest(const ImuSample& s) {
  if (!latest_valid_ || s.t <= latest_imu_.t) return;
  const double dt = s.t - latest_imu_.t;
  const Eigen::Vector3d w = 0.5 * (latest_imu_.gyr + s.gyr) - latest_bg_;
  const Eigen::Quaterniond q1 = (latest_q_ * so3::exp(w * dt)).normalized();
  const Eigen::Vector3d a0 = latest_q_ * (latest_imu_.acc - latest_ba_) - gravity_;
  const Eigen::Vector3d a1 = q1 * (s.acc - latest_ba_) - gravity_;
  const Eigen::Vector3d a = 0.5 * (a0 + a1);
  latest_p_ += latest_v_ * dt + 0.5 * a * dt * dt;
  latest_v_ += a * dt;
  latest_q_ = q1;
  latest_t_ = s.t;
  latest_imu_ = s;
}

ImuSample Estimator::interpolateImu(double t) const {
  bool have_prev = have_boundary_;
  ImuSample prev = boundary_;
  for (const ImuSample& s : imu_) {
    if (s.t <= t) {
      prev = s;
      have_prev = true;
    } else {
      if (!have_prev) {
        ImuSample first = s;
        first.t = t;
        return first;
      }
      return lerp(prev, s, t);
    }
  }
  prev.t = t;  // no sample after t: hold the last one
  return prev;
}

bool Estimator::buildPreintegration(double t, std::shared_ptr<ImuPreintegration>* pre) {
  const ImuSample end = interpolateImu(t);
  const Slot& prev = slots_[frame_count_];
  const Eigen::Map<const Eigen::Vector3d> ba(prev.speedbias + 3), bg(prev.speedbias + 6);
  *pre = std::make_shared<ImuPreintegration>(boundary_, ba, bg, noise_);
  int n = 0;
  for (const ImuSample& s : imu_) {
    if (s.t <= boundary_.t) continue;
    if (s.t >= t) break;
    (*pre)->push(s);
    ++n;
  }
  (*pre)->push(end);
  while (!imu_.empty() && imu_.front().t <= t) imu_.pop_front();
  boundary_ = end;
  return n > 0 || (*pre)->sumDt() > 0;
}

// -------------------------------------------------------------- frame input

EstimatorResult Estimator::processFrame(const FeatureFrame& frame) {
  EstimatorResult res;
  res.t = frame.t;
  res.initialized = initialized_;
  const double t = frame.t + td_;
  if (!std::isfinite(t) || (frame_count_ >= 0 && t <= slots_[frame_count_].t)) {
    res.init_message = "frame time " + std::to_string(frame.t) + " is not after the previous frame; skipped";
    return res;
  }
  dynamicity_may_veto_ = frame.dynamicity_may_veto;
  const int slot = frame_count_ + 1;
  Slot& s = slots_[slot];
  s = Slot();
  s.t = t;
  if (slot == 0) {
    boundary_ = interpolateImu(t);
    have_boundary_ = true;
    while (!imu_.empty() && imu_.front().t <= t) imu_.pop_front();
  } else {
    if (!buildPreintegration(t, &s.pre)) {
      res.init_message = "no IMU between frames";
    }
    // Predict the new state from the previous one.
    const Slot& p = slots_[slot - 1];
    const Eigen::Map<const Eigen::Vector3d> vi(p.speedbias), ba(p.speedbias + 3), bg(p.speedbias + 6);
    Eigen::Vector3d pj, vj;
    Eigen::Quaterniond qj;
    s.pre->predict(posePosition(p.pose), poseRotation(p.pose), vi, ba, bg, gravity_, &pj, &qj, &vj);
    writePose(pj, qj, s.pose);
    for (int i = 0; i < 3; ++i) {
      s.speedbias[i] = vj[i];
      s.speedbias[3 + i] = ba[i];
      s.speedbias[6 + i] = bg[i];
    }
  }
  frame_count_ = slot;
  const bool keyframe = features_.addFrame(slot, frame, td_);
  if (slot > 0 && s.pre) {
    // Two speeds per track, the smaller counts: the tracker's last step, and
    // the step from the previous window frame with the gyroscope's rotation
    // over it taken out (a hand's tremor turns the view by tens of px/s
    // while the camera stands still).
    const Eigen::Map<const Eigen::Vector3d> bg(slots_[slot - 1].speedbias + 6);
    const Eigen::Matrix3d R_bc = poseRotation(extrinsic_).toRotationMatrix();
    const Eigen::Matrix3d R_cur_prev = R_bc.transpose() * s.pre->deltaQ().toRotationMatrix().transpose() * R_bc;
    const double interval = s.t - slots_[slot - 1].t;
    std::vector<double> speed_px;
    for (const auto& kv : features_.tracks()) {
      const FeatureTrack& f = kv.second;
      if (f.endFrame() != slot || f.obs.size() < 2) continue;
      const TrackObservation& cur = f.obs.back();
      const Eigen::Vector3d turned = R_cur_prev * f.obs[f.obs.size() - 2].pt;
      const double derotated =
          turned.z() > 0 ? (cur.pt.head<2>() - turned.head<2>() / turned.z()).norm() / interval : cur.vel.norm();
      speed_px.push_back(std::min(cur.vel.norm(), derotated) * focalLength());
    }
    const bool tracks_still = isStandstill(*s.pre, bg, speed_px);
    s.at_rest = tracks_still;
    if (!tracks_still) {
      imu_rest_check_.restart();
    } else if (initialized_) {
      const Slot& p = slots_[slot - 1];
      const Eigen::Map<const Eigen::Vector3d> ba(p.speedbias + 3);
      const Eigen::Vector3d dv =
          poseRotation(p.pose) * s.pre->correctedDeltaV(ba, bg) - gravity_ * s.pre->sumDt();
      const double variance =
          s.pre->covariance().block<3, 3>(kV, kV).trace() / 3.0 * imu_noise_scale_.variance();
      s.at_rest = imu_rest_check_.accept(s.t, dv, variance);
    }
  }
  res.at_rest = s.at_rest;
  last_keyframe_ = keyframe;
  res.keyframe = keyframe;
  for (const auto& kv : features_.tracks()) {
    auto it = weights_.emplace(kv.first, FeatureWeightState()).first;
    if (kv.second.endFrame() == slot) it->second.dynamicity = kv.second.obs.back().dynamicity;
  }

  const int rest_start = !initialized_ && config_.init_from_rest ? restStartSlot() : -1;
  if (rest_start >= 0) {
    res.init_attempted = true;
    res.init_attempt.t = frame.t;
    if (tryInitializeFromRest(rest_start, &res.init_attempt)) {
      initialized_ = true;
    } else {
      res.init_message = res.init_attempt.message;
    }
  }
  if (!initialized_) {
    if (frame_count_ >= 2 && slots_[frame_count_].t - slots_[frame_count_ - 2].t <= kInitFrameSpacing + 1e-6) {
      dropSecondNewest();
      return res;
    }
    if (frame_count_ < windowSize()) return res;
    res.init_attempted = true;
    res.init_attempt.t = frame.t;
    if (!tryInitialize(&res.init_attempt)) {
      res.init_message = res.init_attempt.message;
      slideBeforeInitialization(keyframe);
      return res;
    }
    initialized_ = true;
  }
  const bool first_solve = solves_since_init_ == 0;

  // One solve (with optional weight rounds), failure check, then slide.
  pre_solve_p_ = posePosition(slots_[frame_count_].pose);
  pre_solve_q_ = poseRotation(slots_[frame_count_].pose);
  features_.triangulate(windowPosesForFeatures());
  optimize(&res);
  const std::map<int64_t, double> errors_px = solvedFeatureErrorsPx();
  std::string reason;
  const bool failed = detectFailure(errors_px, &reason);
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
    res.initialized = false;
    res.pose_valid = false;
    res.reset_reason = reason;
    return res;
  }
  features_.removeBadDepths();
  updateReprojectionNoise(errors_px);
  if (config_.dynamicity_mode == DynamicityMode::kOff) removeReprojectionOutliers(errors_px);
  if (config_.stereo()) removeStereoMismatches();
  res.initialized = true;
  res.pose_valid = true;
  res.pose.t = frame.t;
  res.pose.p = posePosition(slots_[frame_count_].pose);
  res.pose.q = poseRotation(slots_[frame_count_].pose);
  res.velocity = Eigen::Map<const Eigen::Vector3d>(slots_[frame_count_].speedbias);
  res.imu_noise_sigma_scale = imu_noise_scale_.sigma();
  res.td = td_;
  const auto slide_start = std::chrono::steady_clock::now();
  slideWindow(keyframe);
  res.marginalization_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - slide_start).count();
  updateLatestState();
  return res;
}

// --------------------------------------------------------- initialization

// The parallax threshold keeps InitOptions' VINS meaning (pixels at a
// virtual focal of 460, the same angle on every sensor); the SfM outlier
// gate is in the real camera's pixels, where its noise is.
InitOptions Estimator::initOptions() const {
  InitOptions options;
  options.max_reprojection_error = 3.0 / focalLength();
  options.g_norm = config_.g_norm;
  return options;
}

bool Estimator::tryInitialize(InitAttempt* attempt) {
  std::string* message = &attempt->message;
  std::vector<InitFrame> frames(frame_count_ + 1);
  for (int k = 0; k <= frame_count_; ++k) {
    frames[k].t = slots_[k].t;
    frames[k].preintegration = slots_[k].pre;
  }
  // The window must not initialize on moving objects (DESIGN.md §3): with
  // events, features whose dynamicity is above the mask threshold sit out,
  // if that dynamicity came from fully compensated maps.
  const bool use_events = config_.dynamicity_mode == DynamicityMode::kEvents && dynamicity_may_veto_;
  for (const auto& kv : features_.tracks()) {
    const FeatureTrack& f = kv.second;
    if (use_events && f.obs.back().dynamicity > config_.dyn_mask_thresh) {
      ++attempt->tracks_left_out_dynamic;
      continue;
    }
    for (size_t k = 0; k < f.obs.size(); ++k)
      frames[f.start_frame + k].features[f.id] = f.obs[k].pt.head<2>();
  }
  const WindowPoses ex = windowPosesForFeatures();
  const InitOptions options = initOptions();
  InitResult result;
  const bool ok = initializeMonocularVio(frames, ex.R_bc, ex.t_bc, options, &result, message);
  attempt->diagnostics = result.diagnostics;
  if (!ok) return false;
  const size_t states = frames.size() - static_cast<size_t>(result.first_frame);
  if (result.first_frame < 0 || result.q_wb.size() != states || result.p_wb.size() != states ||
      result.v_wb.size() != states) {
    *message = "initialization returned a wrong number of states";
    return false;
  }
  // The oldest frames the initialization could not use leave the window.
  for (int k = 0; k < result.first_frame; ++k) {
    features_.removeOldestNoDepth();
    shiftSlots(0);
  }
  if (result.first_frame > 0) {
    slots_[0].pre.reset();
    for (auto it = weights_.begin(); it != weights_.end();)
      it = features_.tracks().count(it->first) ? std::next(it) : weights_.erase(it);
  }
  gravity_ = result.gravity;
  init_gyro_bias_ = result.gyro_bias;
  for (int k = 0; k <= frame_count_; ++k) {
    Slot& s = slots_[k];
    writePose(result.p_wb[k], result.q_wb[k], s.pose);
    for (int i = 0; i < 3; ++i) {
      s.speedbias[i] = result.v_wb[k][i];
      s.speedbias[3 + i] = 0.0;
      s.speedbias[6 + i] = result.gyro_bias[i];
    }
    if (s.pre) s.pre->repropagate(Eigen::Vector3d::Zero(), result.gyro_bias);
  }
  // Depths from the SfM landmarks where available, triangulation otherwise.
  const WindowPoses poses = windowPosesForFeatures();
  for (auto& kv : features_.tracks()) {
    FeatureTrack& f = kv.second;
    f.inv_depth = -1.0;
    auto lm = result.landmarks.find(f.id);
    if (lm == result.landmarks.end()) continue;
    const int i = f.start_frame;
    const Eigen::Vector3d P_b = poses.q[i].conjugate() * (lm->second - poses.p[i]);
    const Eigen::Vector3d P_c = poses.R_bc.transpose() * (P_b - poses.t_bc);
    if (P_c.z() > 0.1) f.inv_depth = 1.0 / P_c.z();
  }
  features_.triangulate(poses);
  attempt->accepted = true;
  return true;
}

// The window's frames from the start of the rest on get the IMU's gravity
// direction, the mean gyroscope rate as bias and zero velocity; older frames
// leave the window. Features keep no depth until the camera moves.
int Estimator::restStartSlot() const {
  const RestInitOptions options;
  for (int k = 0; k < frame_count_; ++k) {
    if (slots_[frame_count_].t - slots_[k].t < options.min_rest_s) break;
    std::vector<std::vector<Eigen::Vector2d>> tracks;
    for (const auto& kv : features_.tracks()) {
      const FeatureTrack& f = kv.second;
      if (f.start_frame > k || f.endFrame() != frame_count_) continue;
      std::vector<Eigen::Vector2d> positions;
      for (size_t j = static_cast<size_t>(k - f.start_frame); j < f.obs.size(); ++j)
        positions.push_back(f.obs[j].pt.head<2>());
      tracks.push_back(std::move(positions));
    }
    if (tracksStoodStill(tracks, options)) return k;
  }
  return -1;
}

bool Estimator::tryInitializeFromRest(int first, InitAttempt* attempt) {
  std::vector<ImuSample> samples;
  for (int k = first + 1; k <= frame_count_; ++k)
    if (slots_[k].pre)
      for (const ImuSample& sample : slots_[k].pre->samples())
        if (samples.empty() || sample.t > samples.back().t) samples.push_back(sample);
  RestInitOptions options;
  options.g_norm = config_.g_norm;
  RestInitResult rest;
  attempt->diagnostics.refused_at = "rest";
  attempt->diagnostics.frames = frame_count_ + 1 - first;
  attempt->diagnostics.tracks = static_cast<int>(features_.tracks().size());
  if (frame_count_ - first < 1) {
    attempt->message = "rest initialization: fewer than two frames at rest in the window";
    return false;
  }
  if (!initializeFromRest(samples, options, &rest, &attempt->message)) {
    attempt->message = "rest initialization: " + attempt->message;
    return false;
  }
  for (int k = 0; k < first; ++k) {
    features_.removeOldestNoDepth();
    shiftSlots(0);
  }
  if (first > 0) {
    slots_[0].pre.reset();
    for (auto it = weights_.begin(); it != weights_.end();)
      it = features_.tracks().count(it->first) ? std::next(it) : weights_.erase(it);
  }
  gravity_ = Eigen::Vector3d(0, 0, config_.g_norm);
  init_gyro_bias_ = rest.gyro_bias;
  Eigen::Quaterniond q = rest.q_wb;
  for (int k = 0; k <= frame_count_; ++k) {
    Slot& s = slots_[k];
    if (s.pre) {
      s.pre->repropagate(Eigen::Vector3d::Zero(), rest.gyro_bias);
      if (k > 0) q = (q * s.pre->deltaQ()).normalized();
    }
    writePose(Eigen::Vector3d::Zero(), q, s.pose);
    for (int i = 0; i < 3; ++i) {
      s.speedbias[i] = 0.0;
      s.speedbias[3 + i] = 0.0;
      s.speedbias[6 + i] = rest.gyro_bias[i];
    }
    s.at_rest = true;
  }
  for (auto& kv : features_.tracks()) kv.second.inv_depth = -1.0;
  attempt->diagnostics.refused_at.clear();
  attempt->diagnostics.span_s = slots_[frame_count_].t - slots_[0].t;
  char buf[200];
  std::snprintf(buf, sizeof(buf),
                "initialized at rest: %.2f s still, gyroscope bias %.4f rad/s, specific force %.3f m/s^2 "
                "(halves differ by %.3f, limit %.3f)",
                rest.span_s, rest.gyro_bias.norm(), rest.mean_specific_force.norm(), rest.half_difference,
                rest.half_difference_limit);
  attempt->message = buf;
  attempt->accepted = true;
  return true;
}

// A window that grew long through a standstill (no keyframes: the second
// newest goes) sheds its oldest frame instead, so that frames from before
// the stop do not stay in every later attempt.
void Estimator::slideBeforeInitialization(bool keyframe) {
  slideWindow(keyframe || slots_[frame_count_].t - slots_[0].t > kMaxInitWindowSpan);
}

void Estimator::refuseInitialization() {
  initialized_ = false;
  solves_since_init_ = 0;
  reprojection_noise_px_ = -1.0;
  prior_.reset();
  gravity_ = Eigen::Vector3d(0, 0, config_.g_norm);
  init_gyro_bias_.setZero();
  for (auto& kv : features_.tracks()) kv.second.inv_depth = -1.0;
  for (auto& kv : weights_) kv.second = FeatureWeightState{1.0, kv.second.dynamicity, 0};
  latest_valid_ = false;
}

// ------------------------------------------------------------ optimization

void Estimator::optimize(EstimatorResult* result) {
  const int max_rounds = std::max(1, config_.alternating_max_iter);
  double solve_ms = 0.0;
  int rounds = 0;
  if (solves_since_init_ == 0) {
    for (int i = 0; i < kImuNoiseSettleSolves; ++i) {
      WeightRound info;
      solveOnce(&solve_ms, &result->features, &info, true);
      if (std::abs(std::log(last_imu_noise_step_)) < std::log(kImuNoiseSettledStep)) break;
    }
  }
  for (int round = 0; round < max_rounds; ++round) {
    WeightRound info;
    info.round = round;
    solveOnce(&solve_ms, &result->features, &info);
    ++rounds;
    if (!weight_update_ || config_.dynamicity_mode == DynamicityMode::kOff) break;
    visualCosts(&info);
    const bool again = weight_update_(info, &weights_);
    if (!again) break;
  }
  // n_i counts the frames in which feature i was optimized.
  for (auto& kv : features_.tracks())
    if (features_.usable(kv.second, windowSize()) && kv.second.inv_depth > 0)
      ++weights_[kv.first].times_optimized;
  result->solve_ms = solve_ms;
  result->alternating_rounds = rounds;
}

void Estimator::solveOnce(double* solve_ms, int* num_features, WeightRound* round, bool settling_imu_noise) {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  FactorStore store;
  PoseManifold manifold;

  for (int k = 0; k <= frame_count_; ++k) {
    problem.AddParameterBlock(slots_[k].pose, 7, &manifold);
    problem.AddParameterBlock(slots_[k].speedbias, 9);
  }
  // Calibration stays fixed until the window has settled after
  // initialization: a free extrinsic or td would otherwise absorb the
  // initial scale and bias errors (metres of extrinsic translation).
  const bool calibrate = solves_since_init_ >= kCalibrationSettleSolves;
  problem.AddParameterBlock(extrinsic_, 7, &manifold);
  if (config_.estimate_extrinsic == 0 || !calibrate) problem.SetParameterBlockConstant(extrinsic_);
  if (config_.stereo()) {
    problem.AddParameterBlock(extrinsic1_, 7, &manifold);
    if (config_.estimate_extrinsic == 0 || !calibrate) problem.SetParameterBlockConstant(extrinsic1_);
  }
  td_block_[0] = td_;
  if (config_.estimate_td) {
    problem.AddParameterBlock(td_block_, 1);
    if (!calibrate) problem.SetParameterBlockConstant(td_block_);
  }

  if (prior_) {
    bool ok = true;
    for (double* b : prior_->blocks) ok &= problem.HasParameterBlock(b);
    if (ok) problem.AddResidualBlock(store.keep(new MarginalizationFactor(prior_)), nullptr, prior_->blocks);
  } else {
    problem.AddResidualBlock(store.keep(new BiasPriorFactor(Eigen::Vector3d::Zero(), init_gyro_bias_)), nullptr,
                             slots_[0].speedbias);
  }
  std::vector<ceres::ResidualBlockId> imu_blocks;
  for (int k = 1; k <= frame_count_; ++k) {
    const auto& pre = slots_[k].pre;
    if (!pre || pre->sumDt() <= 0 || pre->sumDt() > kMaxImuInterval) continue;
    const Eigen::Map<const Eigen::Vector3d> ba(slots_[k - 1].speedbias + 3), bg(slots_[k - 1].speedbias + 6);
    if ((ba - pre->linearizedBa()).norm() > kRepropagateAccBias ||
        (bg - pre->linearizedBg()).norm() > kRepropagateGyroBias)
      pre->repropagate(ba, bg);
    imu_blocks.push_back(problem.AddResidualBlock(store.keep(new ImuFactor(pre, gravity_, imu_noise_scale_.variance())),
                                                  nullptr, slots_[k - 1].pose, slots_[k - 1].speedbias,
                                                  slots_[k].pose, slots_[k].speedbias));
  }
  // A frame seen at a standstill has no velocity: movers crossing the view
  // cannot drag the window while the IMU and the static tracks agree.
  for (int k = 0; k <= frame_count_; ++k)
    if (slots_[k].at_rest)
      problem.AddResidualBlock(store.keep(new ZeroVelocityFactor(kStandstillVelocitySigma)), nullptr,
                               slots_[k].speedbias);
  const VisualBlocks blocks = visualBlocks(config_.estimate_td);
  int n_features = 0;
  std::vector<double*> inverse_depths;
  for (auto& kv : features_.tracks()) {
    FeatureTrack& f = kv.second;
    if (!features_.usable(f, windowSize()) || f.inv_depth <= 0) continue;
    ++n_features;
    inverse_depths.push_back(&f.inv_depth);
    const double* weight = &weights_[f.id].weight;
    ceres::LossFunction* loss = store.keep(new WeightedLoss(robust_loss_.get(), weight));
    for (const VisualResidual& r : visualResiduals(f, blocks, &store)) problem.AddResidualBlock(r.cost, loss, r.blocks);
  }
  *num_features = n_features;

  const Eigen::Vector3d p0 = posePosition(slots_[0].pose);
  const Eigen::Quaterniond q0 = poseRotation(slots_[0].pose);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.trust_region_strategy_type = ceres::DOGLEG;
  const bool refine_init = solves_since_init_ == 0;
  so.max_num_iterations =
      refine_init ? std::max(config_.max_num_iterations, kInitRefineIterations) : config_.max_num_iterations;
  // Later alternating rounds start at the previous round's solution and only
  // follow a change of weights: fewer iterations keep mode events cheap.
  if (round->round > 0 && !refine_init) so.max_num_iterations = std::max(1, config_.max_num_iterations / 2);
  // A wall-clock limit makes results depend on machine load: not when deterministic.
  so.max_solver_time_in_seconds = options_.deterministic || refine_init ? 1e6 : config_.max_solver_time;
  so.num_threads = options_.deterministic ? 1 : std::max(1, options_.num_threads);
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  *solve_ms += summary.total_time_in_seconds * 1000.0;
  if (round->round == 0 && !(refine_init && settling_imu_noise)) ++solves_since_init_;
  round->initial_cost = summary.initial_cost;
  round->final_cost = summary.final_cost;
  if (config_.estimate_td) td_ = td_block_[0];
  last_imu_noise_step_ = 1.0;
  // Without features (at rest after an initialization from rest) nothing
  // tells the IMU's noise from the states'.
  if (round->round == 0 && initialized_ && !inverse_depths.empty() &&
      (refine_init || solves_since_init_ % kImuNoiseUpdateEvery == 0))
    updateImuNoiseScale(problem, imu_blocks, inverse_depths, refine_init);
  gaugeFix(p0, q0);
}

std::string unsupportedConfigReason(const Config& config) {
  if (!config.use_imu)
    return config.source_file + ": imu: 0 (visual odometry without an IMU) is not supported yet; set imu: 1 and "
           "imu_topic";
  return "";
}

// The stated IMU noise is corrected by what the solved window says: VINS
// configs' per-sample values, Kalibr densities pasted into them and plain
// guesses differ from the truth by up to ~20x in sigma.
// The first solve after initialization takes the whole correction at once
// (the caller solves again while it moves): a window misweighted by 400x
// would otherwise fail that solve and be refused.
void Estimator::updateImuNoiseScale(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& imu_blocks,
                                    const std::vector<double*>& inverse_depths, bool first_solve) {
  const ResidualGroupFit fit = residualGroupFit(problem, imu_blocks, inverse_depths);
  last_imu_noise_step_ = imu_noise_scale_.update(fit, first_solve ? 1.0 : ImuNoiseScale::kGain);
}

// Undoes the drift of the unobservable directions (position, yaw) of slot 0.
void Estimator::gaugeFix(const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0) {
  const Eigen::Matrix3d R_before = q0.toRotationMatrix();
  const Eigen::Matrix3d R_after = poseRotation(slots_[0].pose).toRotationMatrix();
  Eigen::Matrix3d R_fix;
  // Near +-90 deg pitch the yaw is ill-defined: undo the whole rotation.
  if (std::abs(R_before(2, 0)) > 0.99 || std::abs(R_after(2, 0)) > 0.99)
    R_fix = R_before * R_after.transpose();
  else
    R_fix = Eigen::AngleAxisd(yawOf(R_before) - yawOf(R_after), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p0_after = posePosition(slots_[0].pose);
  const Eigen::Quaterniond q_fix(R_fix);
  for (int k = 0; k <= frame_count_; ++k) {
    Slot& s = slots_[k];
    writePose(R_fix * (posePosition(s.pose) - p0_after) + p0, q_fix * poseRotation(s.pose), s.pose);
    Eigen::Map<Eigen::Vector3d> v(s.speedbias);
    v = R_fix * v;
  }
}

void Estimator::visualCosts(WeightRound* round) {
  const VisualBlocks blocks = visualBlocks(config_.estimate_td);
  for (auto& kv : features_.tracks()) {
    FeatureTrack& f = kv.second;
    // Young features (triangulated, not yet in the solve) are scored too, so
    // that a moving one enters its first solve already down-weighted.
    if (f.obs.size() < 2 || f.inv_depth <= 0) continue;
    double sum = 0.0;
    int terms = 0;
    FactorStore store;
    for (const VisualResidual& v : visualResiduals(f, blocks, &store)) {
      Eigen::VectorXd r(v.cost->num_residuals());
      if (!v.cost->Evaluate(v.blocks.data(), r.data(), nullptr) || !r.allFinite()) continue;
      double rho[3];
      robust_loss_->Evaluate(r.squaredNorm(), rho);
      sum += rho[0];
      ++terms;
    }
    if (terms == 0) continue;
    round->residual_costs[f.id] = sum;
    round->residual_terms[f.id] = terms;
    if (!features_.usable(f, windowSize())) round->outside_solve.insert(f.id);
  }
}

std::map<int64_t, double> Estimator::solvedFeatureErrorsPx() const {
  std::vector<const double*> poses;
  for (int k = 0; k <= frame_count_; ++k) poses.push_back(slots_[k].pose);
  std::map<int64_t, double> mean_px;
  for (const auto& kv : features_.tracks()) {
    const FeatureTrack& f = kv.second;
    if (features_.usable(f, windowSize()) && f.inv_depth > 0)
      mean_px[kv.first] = meanReprojectionPx(f, poses, extrinsic_, focalLength());
  }
  return mean_px;
}

double Estimator::misfitLimitPx() const {
  return std::max(kOutlierReprojectionPx, kOutlierNoiseMultiple * reprojection_noise_px_);
}

// The median error of the features an accepted solve keeps (moving ones are
// fewer than half) joins the slow estimate.
void Estimator::updateReprojectionNoise(const std::map<int64_t, double>& errors_px) {
  std::vector<double> px;
  for (const auto& kv : errors_px)
    if (kv.second >= 0 && features_.tracks().count(kv.first)) px.push_back(kv.second);
  if (px.empty()) return;
  std::nth_element(px.begin(), px.begin() + px.size() / 2, px.end());
  const double median = px[px.size() / 2];
  reprojection_noise_px_ = reprojection_noise_px_ < 0
                               ? median
                               : (1 - kNoiseEstimateRate) * reprojection_noise_px_ + kNoiseEstimateRate * median;
}

void Estimator::removeReprojectionOutliers(const std::map<int64_t, double>& errors_px) {
  const double limit_px = misfitLimitPx();
  for (const auto& kv : errors_px)
    if (kv.second > limit_px) features_.tracks().erase(kv.first);
}

// A cam1 match that does not fit the solved states is a matching error (in
// every mode: both images see the same instant, so it is not motion): drop
// that match only, the track keeps its cam0 observations.
void Estimator::removeStereoMismatches() {
  auto& tracks = features_.tracks();
  VisualBlocks px_blocks = visualBlocks(false);
  px_blocks.sqrt_info = focalLength();  // residuals in pixels
  for (auto& kv : tracks) {
    FeatureTrack& f = kv.second;
    if (!features_.usable(f, windowSize()) || f.inv_depth <= 0) continue;
    FactorStore store;
    for (const VisualResidual& v : visualResiduals(f, px_blocks, &store)) {
      if (v.right_obs < 0) continue;
      Eigen::VectorXd r(v.cost->num_residuals());
      if (!v.cost->Evaluate(v.blocks.data(), r.data(), nullptr) || !(r.norm() <= kOutlierReprojectionPx))
        f.obs[v.right_obs].has_right = false;
    }
  }
}

bool Estimator::detectFailure(const std::map<int64_t, double>& errors_px, std::string* reason) const {
  const Slot& s = slots_[frame_count_];
  const Eigen::Map<const Eigen::Vector3d> ba(s.speedbias + 3), bg(s.speedbias + 6);
  char buf[160];
  if (features_.lastTrackedCount() < kMinTrackedFeatures) {
    std::snprintf(buf, sizeof(buf), "too few tracked features (%d < %d)", features_.lastTrackedCount(),
                  kMinTrackedFeatures);
  } else if (!ba.allFinite() || ba.norm() > kMaxAccBias) {
    std::snprintf(buf, sizeof(buf), "accelerometer bias too large (%.2f m/s^2)", ba.norm());
  } else if (!bg.allFinite() || bg.norm() > kMaxGyroBias) {
    std::snprintf(buf, sizeof(buf), "gyroscope bias too large (%.2f rad/s)", bg.norm());
  } else if (!(( posePosition(s.pose) - pre_solve_p_).norm() <= kMaxPositionJump)) {
    std::snprintf(buf, sizeof(buf), "position jump of %.2f m in one solve",
                  (posePosition(s.pose) - pre_solve_p_).norm());
  } else if (so3::log(pre_solve_q_.conjugate() * poseRotation(s.pose)).norm() > kMaxRotationJump) {
    std::snprintf(buf, sizeof(buf), "rotation jump of %.1f deg in one solve",
                  so3::log(pre_solve_q_.conjugate() * poseRotation(s.pose)).norm() * 180.0 / M_PI);
  } else if (solves_since_init_ <= windowSize() || s.at_rest) {
    // Right after initialization the window still holds the alignment's
    // states and features fit them loosely: no misfit check yet. At a
    // standstill the features that do not fit are movers: the IMU and the
    // static tracks agree that nothing moved.
    return false;
  } else {
    // Slower divergence (an accelerometer glitch the states follow without
    // jumping): the features of the solve no longer fit the solved states.
    // Features the weights hold to be moving do not count while they are a
    // minority: a bus filling a third of the view is not the IMU
    // contradicting vision. When most features lost their weight, the
    // states are what is wrong (an IMU fault), and every feature counts.
    std::vector<double> px, px_weighted;
    for (const auto& kv : errors_px) {
      px.push_back(kv.second);
      const auto w = weights_.find(kv.first);
      if (w == weights_.end() || w->second.weight >= kMisfitMinWeight) px_weighted.push_back(kv.second);
    }
    if (px_weighted.size() >= kMisfitMinWeightedShare * px.size()) px.swap(px_weighted);
    return imuContradictsVision(imuVisionAgreement(px, misfitLimitPx()), reason);
  }
  *reason = buf;
  return true;
}

// ------------------------------------------------------------ window slide

WindowPoses Estimator::windowPosesForFeatures() const {
  WindowPoses w;
  for (int k = 0; k <= std::max(frame_count_, 0); ++k) {
    w.p.push_back(posePosition(slots_[k].pose));
    w.q.push_back(poseRotation(slots_[k].pose));
  }
  w.R_bc = poseRotation(extrinsic_).toRotationMatrix();
  w.t_bc = posePosition(extrinsic_);
  w.has_cam1 = config_.stereo();
  w.R_bc1 = poseRotation(extrinsic1_).toRotationMatrix();
  w.t_bc1 = posePosition(extrinsic1_);
  return w;
}

void Estimator::shiftSlots(int from) {
  // Slots from+1..frame_count_ move one down; slot `from` is overwritten.
  for (int k = from; k < frame_count_; ++k) slots_[k] = slots_[k + 1];
  slots_[frame_count_] = Slot();
  --frame_count_;
}

void Estimator::slideWindow(bool marginalize_oldest) {
  if (frame_count_ < windowSize()) return;
  const int N = frame_count_;
  if (marginalize_oldest) {
    if (initialized_) {
      Marginalizer marg;
      FactorStore store;
      if (prior_) {
        MarginalizationResidual r;
        r.cost = store.keep(new MarginalizationFactor(prior_));
        r.blocks = prior_->blocks;
        for (size_t k = 0; k < r.blocks.size(); ++k)
          if (r.blocks[k] == slots_[0].pose || r.blocks[k] == slots_[0].speedbias)
            r.drop.push_back(static_cast<int>(k));
        marg.addResidual(r);
      } else {
        MarginalizationResidual r;
        r.cost = store.keep(new BiasPriorFactor(Eigen::Vector3d::Zero(), init_gyro_bias_));
        r.blocks = {slots_[0].speedbias};
        r.drop = {0};
        marg.addResidual(r);
      }
      const auto& pre = slots_[1].pre;
      if (pre && pre->sumDt() > 0 && pre->sumDt() <= kMaxImuInterval) {
        MarginalizationResidual r;
        r.cost = store.keep(new ImuFactor(pre, gravity_, imu_noise_scale_.variance()));
        r.blocks = {slots_[0].pose, slots_[0].speedbias, slots_[1].pose, slots_[1].speedbias};
        r.drop = {0, 1};
        marg.addResidual(r);
      }
      const VisualBlocks blocks = visualBlocks(config_.estimate_td);
      for (auto& kv : features_.tracks()) {
        FeatureTrack& f = kv.second;
        if (f.start_frame != 0 || !features_.usable(f, windowSize()) || f.inv_depth <= 0) continue;
        const double* weight = &weights_[f.id].weight;
        // Dynamic points are never baked into the prior (DESIGN.md §3).
        if (*weight < config_.margin_weight_thresh) continue;
        ceres::LossFunction* loss = store.keep(new WeightedLoss(robust_loss_.get(), weight));
        for (const VisualResidual& v : visualResiduals(f, blocks, &store)) {
          MarginalizationResidual r;
          r.loss = loss;
          r.cost = v.cost;
          r.blocks = v.blocks;
          for (size_t k = 0; k < r.blocks.size(); ++k)
            if (r.blocks[k] == slots_[0].pose || r.blocks[k] == &f.inv_depth) r.drop.push_back(static_cast<int>(k));
          marg.addResidual(r);
        }
      }
      std::shared_ptr<MarginalizationPrior> prior;
      std::string error;
      if (marg.marginalize(&prior, &error)) {
        // Remap slot k -> k-1 (the data is about to move there).
        for (double*& b : prior->blocks) {
          for (int k = 1; k <= N; ++k) {
            if (b == slots_[k].pose) { b = slots_[k - 1].pose; break; }
            if (b == slots_[k].speedbias) { b = slots_[k - 1].speedbias; break; }
          }
        }
        prior_ = prior;
      } else {
        prior_.reset();
      }
      features_.removeOldest(windowPosesForFeatures());
    } else {
      features_.removeOldestNoDepth();
    }
    shiftSlots(0);
  } else {
    // Drop slot N-1: its IMU data joins the newest interval.
    if (initialized_ && prior_) {
      bool touches = false;
      for (double* b : prior_->blocks) touches |= (b == slots_[N - 1].pose || b == slots_[N - 1].speedbias);
      if (touches) {
        Marginalizer marg;
        FactorStore store;
        MarginalizationResidual r;
        r.cost = store.keep(new MarginalizationFactor(prior_));
        r.blocks = prior_->blocks;
        for (size_t k = 0; k < r.blocks.size(); ++k)
          if (r.blocks[k] == slots_[N - 1].pose || r.blocks[k] == slots_[N - 1].speedbias)
            r.drop.push_back(static_cast<int>(k));
        marg.addResidual(r);
        std::shared_ptr<MarginalizationPrior> prior;
        std::string error;
        if (marg.marginalize(&prior, &error)) {
          for (double*& b : prior->blocks) {
            if (b == slots_[N].pose) b = slots_[N - 1].pose;
            if (b == slots_[N].speedbias) b = slots_[N - 1].speedbias;
          }
          prior_ = prior;
        } else {
          prior_.reset();
        }
      }
    }
    dropSecondNewest();
  }
  // Forget the weights of features that left the window.
  for (auto it = weights_.begin(); it != weights_.end();)
    it = features_.tracks().count(it->first) ? std::next(it) : weights_.erase(it);
}

// Removes slot N-1 = frame_count_-1; its IMU data joins the newest interval.
void Estimator::dropSecondNewest() {
  const int N = frame_count_;
  Slot& dropped = slots_[N - 1];
  const Slot& newest = slots_[N];
  if (dropped.pre && newest.pre) {
    const auto& samples = newest.pre->samples();
    for (size_t k = 1; k < samples.size(); ++k) dropped.pre->push(samples[k]);
  }
  std::shared_ptr<ImuPreintegration> merged = dropped.pre ? dropped.pre : newest.pre;
  features_.removeSecondNewest(N);
  shiftSlots(N - 1);
  slots_[N - 1].pre = merged;
}

void Estimator::updateLatestState() {
  const Slot& s = slots_[frame_count_];
  latest_t_ = s.t;
  latest_p_ = posePosition(s.pose);
  latest_q_ = poseRotation(s.pose);
  latest_v_ = Eigen::Map<const Eigen::Vector3d>(s.speedbias);
  latest_ba_ = Eigen::Map<const Eigen::Vector3d>(s.speedbias + 3);
  latest_bg_ = Eigen::Map<const Eigen::Vector3d>(s.speedbias + 6);
  latest_imu_ = boundary_;
  latest_valid_ = true;
  // Replay the IMU that already arrived after the frame.
  for (const ImuSample& m : imu_) propagateLatest(m);
}

// -------------------------------------------------------------- accessors

TimedPose Estimator::latestPose() const {
  TimedPose p;
  p.t = latest_t_ - td_;
  p.p = latest_p_;
  p.q = latest_q_;
  return p;
}

std::vector<TimedPose> Estimator::windowPoses() const {
  std::vector<TimedPose> out;
  for (int k = 0; k <= frame_count_; ++k) {
    TimedPose p;
    p.t = slots_[k].t - td_;
    p.p = posePosition(slots_[k].pose);
    p.q = poseRotation(slots_[k].pose);
    out.push_back(p);
  }
  return out;
}

std::map<int64_t, Eigen::Vector3d> Estimator::landmarks() const {
  std::map<int64_t, Eigen::Vector3d> out;
  if (!initialized_ || frame_count_ < 0) return out;
  const WindowPoses poses = windowPosesForFeatures();
  for (const auto& kv : features_.tracks())
    if (kv.second.inv_depth > 0 && kv.second.start_frame <= frame_count_)
      out[kv.first] = FeatureManager::worldPoint(kv.second, poses);
  return out;
}

Eigen::Matrix4d Estimator::bodyTCam() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = poseRotation(extrinsic_).toRotationMatrix();
  T.block<3, 1>(0, 3) = posePosition(extrinsic_);
  return T;
}

}  // namespace e2vins
