// The estimator's initialization driver: collects the window, runs the
// visual-inertial initialization on it and writes its states into the
// window, or keeps the frames for the next attempt.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "e2vins/estimator/estimator.h"
#include "e2vins/estimator/rest_initialization.h"

namespace e2vins {
namespace {

// Before initialization the window keeps frames at least this far apart
// (s): a longer window makes the metric scale and gravity observable from
// forward driving, whose accelerations are small over one second.
constexpr double kInitFrameSpacing = 0.2;
// Longest window (s) an initialization attempt uses.
constexpr double kMaxInitWindowSpan = 4.0;

}  // namespace

bool Estimator::advanceInitialization(const FeatureFrame& frame, bool keyframe, EstimatorResult* res) {
  const int rest_start = config_.init_from_rest ? restStartSlot() : -1;
  if (rest_start >= 0) {
    res->init_attempted = true;
    res->init_attempt.t = frame.t;
    if (tryInitializeFromRest(rest_start, &res->init_attempt)) {
      initialized_ = true;
      moveWindowToResumePose();
      return true;
    }
    res->init_message = res->init_attempt.message;
  }
  const int newest = window_.newest();
  if (newest >= 2 && window_.time(newest) - window_.time(newest - 2) <= kInitFrameSpacing + 1e-6) {
    dropSecondNewest();
    return false;
  }
  if (newest < windowSize()) return false;
  res->init_attempted = true;
  res->init_attempt.t = frame.t;
  if (!tryInitialize(&res->init_attempt)) {
    res->init_message = res->init_attempt.message;
    slideBeforeInitialization(keyframe);
    return false;
  }
  initialized_ = true;
  moveWindowToResumePose();
  return true;
}

void Estimator::moveWindowToResumePose() {
  if (!resume_valid_ || window_.newest() < 0) return;
  const Eigen::Vector3d up = gravity_.normalized();
  const Eigen::Quaterniond q0 = window_.rotation(0);
  // Heading: the body axis farther from vertical, projected on the horizontal
  // plane; the same axis in both poses, so the angle between them is the yaw.
  const Eigen::Vector3d x0 = q0 * Eigen::Vector3d::UnitX(), y0 = q0 * Eigen::Vector3d::UnitY();
  const bool use_x = std::abs(x0.dot(up)) < std::abs(y0.dot(up));
  auto horizontal = [&](const Eigen::Quaterniond& q) {
    const Eigen::Vector3d a = q * (use_x ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY());
    return Eigen::Vector3d(a - a.dot(up) * up);
  };
  const Eigen::Vector3d from = horizontal(q0), to = horizontal(resume_q_);
  if (from.norm() < 1e-6 || to.norm() < 1e-6) return;
  const double yaw = std::atan2(from.cross(to).dot(up), from.dot(to));
  const Eigen::Quaterniond R(Eigen::AngleAxisd(yaw, up));
  const Eigen::Vector3d p0 = window_.position(0);
  for (int k = 0; k <= window_.newest(); ++k) {
    window_.setPose(k, R * (window_.position(k) - p0) + resume_p_, (R * window_.rotation(k)).normalized());
    window_.setVelocity(k, R * window_.velocity(k));
  }
}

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
  std::vector<InitFrame> frames(window_.newest() + 1);
  for (int k = 0; k <= window_.newest(); ++k) {
    frames[k].t = window_.time(k);
    frames[k].preintegration = window_.preintegration(k);
  }
  // The window must not initialize on moving objects: with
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
    window_.remove(0);
  }
  if (result.first_frame > 0) {
    window_.setPreintegration(0, nullptr);
    forgetWeightsOfLostFeatures();
  }
  gravity_ = result.gravity;
  init_gyro_bias_ = result.gyro_bias;
  for (int k = 0; k <= window_.newest(); ++k) {
    window_.setPose(k, result.p_wb[k], result.q_wb[k]);
    window_.setVelocity(k, result.v_wb[k]);
    window_.setBiases(k, Eigen::Vector3d::Zero(), result.gyro_bias);
    if (window_.preintegration(k)) window_.preintegration(k)->repropagate(Eigen::Vector3d::Zero(), result.gyro_bias);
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

int Estimator::restStartSlot() const {
  const RestInitOptions options;
  const int newest = window_.newest();
  for (int k = 0; k < newest; ++k) {
    if (window_.time(newest) - window_.time(k) < options.min_rest_s) break;
    std::vector<std::vector<Eigen::Vector2d>> tracks;
    for (const auto& kv : features_.tracks()) {
      const FeatureTrack& f = kv.second;
      if (f.start_frame > k || f.endFrame() != newest) continue;
      std::vector<Eigen::Vector2d> positions;
      for (size_t j = static_cast<size_t>(k - f.start_frame); j < f.obs.size(); ++j)
        positions.push_back(f.obs[j].pt.head<2>());
      tracks.push_back(std::move(positions));
    }
    if (tracksStoodStill(tracks, options)) return k;
  }
  return -1;
}

// The window's frames from the start of the rest on get the IMU's gravity
// direction, the mean gyroscope rate as bias and zero velocity; older frames
// leave the window. Features keep no depth until the camera moves.
bool Estimator::tryInitializeFromRest(int first, InitAttempt* attempt) {
  const int newest = window_.newest();
  std::vector<ImuSample> samples;
  for (int k = first + 1; k <= newest; ++k)
    if (window_.preintegration(k))
      for (const ImuSample& sample : window_.preintegration(k)->samples())
        if (samples.empty() || sample.t > samples.back().t) samples.push_back(sample);
  RestInitOptions options;
  options.g_norm = config_.g_norm;
  RestInitResult rest;
  attempt->diagnostics.refused_at = "rest";
  attempt->diagnostics.frames = newest + 1 - first;
  attempt->diagnostics.tracks = static_cast<int>(features_.tracks().size());
  if (!initializeFromRest(samples, options, &rest, &attempt->message)) {
    attempt->message = "rest initialization: " + attempt->message;
    return false;
  }
  for (int k = 0; k < first; ++k) {
    features_.removeOldestNoDepth();
    window_.remove(0);
  }
  if (first > 0) {
    window_.setPreintegration(0, nullptr);
    forgetWeightsOfLostFeatures();
  }
  gravity_ = Eigen::Vector3d(0, 0, config_.g_norm);
  init_gyro_bias_ = rest.gyro_bias;
  Eigen::Quaterniond q = rest.q_wb;
  for (int k = 0; k <= window_.newest(); ++k) {
    const std::shared_ptr<ImuPreintegration>& pre = window_.preintegration(k);
    if (pre) {
      pre->repropagate(Eigen::Vector3d::Zero(), rest.gyro_bias);
      if (k > 0) q = (q * pre->deltaQ()).normalized();
    }
    window_.setPose(k, Eigen::Vector3d::Zero(), q);
    window_.setVelocity(k, Eigen::Vector3d::Zero());
    window_.setBiases(k, Eigen::Vector3d::Zero(), rest.gyro_bias);
    window_.setAtRest(k, true);
  }
  for (auto& kv : features_.tracks()) kv.second.inv_depth = -1.0;
  attempt->diagnostics.refused_at.clear();
  attempt->diagnostics.span_s = window_.time(window_.newest()) - window_.time(0);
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
// At rest the frames add no parallax and each replaces the one before it, so
// the window's frames would all date from before the stop; the first frame
// at rest is kept instead, as the start the rest test measures from.
void Estimator::slideBeforeInitialization(bool keyframe) {
  const int second = window_.newest() - 1;
  const bool rest_onset = second >= 1 && window_.atRest(second) && !window_.atRest(second - 1);
  slideWindow(keyframe || rest_onset || window_.time(window_.newest()) - window_.time(0) > kMaxInitWindowSpan);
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
  latest_.invalidate();
}

}  // namespace e2vins
