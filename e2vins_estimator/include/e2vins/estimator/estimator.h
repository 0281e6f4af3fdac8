// Sliding-window monocular visual-inertial estimator: a
// window of window_size + 1 frames with IMU preintegrations between them,
// visual initialization when the window is first full (before that, frames
// are kept about 0.2 s apart so the window spans ~2 s), then per frame a
// Ceres solve over prior + IMU + weighted inverse-depth reprojection factors,
// marginalization of the oldest frame (when the second newest is a keyframe)
// or dropping of the second newest, removal of features with large
// reprojection errors (mode off), failure detection with reset, and IMU
// propagation of the latest state at IMU rate.
//
// Not thread-safe: one owner feeds it in timestamp order.
//
// The implementation, one job per file: estimator.cpp (frame intake and the
// per-frame sequence), estimator_initialization.cpp, estimator_residuals.cpp
// (the window problem), estimator_solve.cpp, estimator_slide.cpp
// (marginalization), estimator_failure.cpp (failure detection, outliers),
// estimator_outputs.cpp, estimator_stereo_vo.cpp (imu: 0 with two cameras:
// the same window without IMU terms); the state lives in SlidingWindow,
// ImuBuffer and PropagatedState.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <ceres/loss_function.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/common/config.h"
#include "e2vins/common/types.h"
#include "e2vins/estimator/feature_manager.h"
#include "e2vins/estimator/imu_buffer.h"
#include "e2vins/estimator/imu_noise_scale.h"
#include "e2vins/estimator/imu_preintegration.h"
#include "e2vins/estimator/initialization.h"
#include "e2vins/estimator/marginalization.h"
#include "e2vins/estimator/propagated_state.h"
#include "e2vins/estimator/sliding_window.h"

namespace e2vins {

// Per-feature dynamicity weight state. The reprojection
// residuals of feature i enter the cost as weight_i^2 * rho(|r|^2). Entries
// are created when a feature enters the window, erased when it leaves.
struct FeatureWeightState {
  double weight = 1.0;
  double dynamicity = 0.0;  // d̄_i: copied each frame from the newest FeatureObservation::dynamicity
  int times_optimized = 0;  // n_i: frames in which the feature was in the solve
};

struct EstimatorOptions {
  // Single-threaded Ceres and no wall-clock limit (max_solver_time ignored,
  // max_num_iterations still applies): results independent of machine load.
  bool deterministic = false;
  // Ceres threads when not deterministic. One: a window of ~10 frames and
  // ~150 landmarks is too small to split, and a second thread cost more in
  // synchronization than it saved (viode 60 s: 21-25 s wall with 2, 19-20 s with 1).
  int num_threads = 1;
};

struct EstimatorResult {
  double t = 0.0;
  bool initialized = false;
  bool pose_valid = false;      // initialized and this frame solved
  TimedPose pose;               // newest window frame (body in world)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  bool keyframe = false;        // the second newest frame stayed
  double solve_ms = 0.0;        // Ceres time of this frame (all rounds)
  double marginalization_ms = 0.0;  // building the prior when sliding
  int alternating_rounds = 0;
  int features = 0;             // features in the optimization
  std::string reset_reason;     // non-empty if the estimator reset on this frame
  std::string init_message;     // why initialization failed this frame, if tried
  bool at_rest = false;         // the camera stood still at this frame (zero-velocity update)
  bool init_attempted = false;  // init_attempt holds this frame's attempt
  InitAttempt init_attempt;
  // Factor the stated IMU noise sigma is corrected by (imu_noise_scale.h).
  double imu_noise_sigma_scale = 1.0;
  double td = 0.0;  // camera-IMU time offset in use (estimated with estimate_td)
};

// What the weight update sees after each solve of a frame.
struct WeightRound {
  int round = 0;                 // 0-based solve index within this frame
  double initial_cost = 0.0;     // Ceres cost before / after this solve
  double final_cost = 0.0;
  // Per feature with a depth and at least two observations: S_i = Σ_j
  // rho(|r_ij|^2) of its unweighted reprojection residuals at the solved
  // states, and the number of residuals in that sum.
  std::map<int64_t, double> residual_costs;
  std::map<int64_t, int> residual_terms;
  // Of those, the ones too young to be in the solve: their weights do not
  // move the states yet, but they enter their first solve with them.
  std::set<int64_t> outside_solve;
};

// Called after every solve of a frame (also after the last allowed one, so
// the weights always reflect the newest states); may change the weights and
// returns true to solve again with them. At most config.alternating_max_iter
// solves per frame; never called in dynamicity mode off.
using WeightRoundFn =
    std::function<bool(const WeightRound& round, std::map<int64_t, FeatureWeightState>* weights)>;
// The same with only the per-feature costs S_i.
using WeightUpdateFn = std::function<bool(const std::map<int64_t, double>& residual_costs,
                                          std::map<int64_t, FeatureWeightState>* weights)>;

// window_residuals.h
struct VisualBlocks;
struct FactorStore;
struct WindowResiduals;
enum class ResidualScope;

// Why the estimator cannot run a config that loads (empty if it can).
std::string unsupportedConfigReason(const Config& config);

class Estimator {
 public:
  explicit Estimator(const Config& config, const EstimatorOptions& options = {});
  ~Estimator();

  // IMU samples in time order (older or non-finite samples are dropped and
  // counted). Also propagates the latest state.
  void addImu(const ImuSample& sample);
  // A feature frame; the IMU up to frame.t + td should already be added.
  EstimatorResult processFrame(const FeatureFrame& frame);
  // What each initialization attempt is held to, for this camera.
  InitOptions initOptions() const;

  void setWeightUpdate(WeightRoundFn fn) { weight_update_ = std::move(fn); }
  void setWeightUpdate(WeightUpdateFn fn);
  std::map<int64_t, FeatureWeightState>& featureWeights() { return weights_; }
  const std::map<int64_t, FeatureWeightState>& featureWeights() const { return weights_; }

  bool initialized() const { return initialized_; }
  // Latest IMU-propagated state (valid once initialized).
  bool latestStateValid() const { return initialized_ && latest_.valid(); }
  TimedPose latestPose() const;
  Eigen::Vector3d latestVelocity() const { return latest_.velocity(); }
  Eigen::Vector3d latestAccBias() const { return latest_.accBias(); }
  Eigen::Vector3d latestGyroBias() const { return latest_.gyroBias(); }
  // Window frames 0..frame_count (body in world).
  std::vector<TimedPose> windowPoses() const;
  // Triangulated landmarks of the window in the world frame, by feature id.
  std::map<int64_t, Eigen::Vector3d> landmarks() const;
  Eigen::Vector3d gravity() const { return gravity_; }
  Eigen::Matrix4d bodyTCam() const;
  double td() const { return td_; }
  uint64_t droppedImu() const { return imu_.dropped(); }
  // Resets to the uninitialized state after a failure. Keeps the IMU that
  // already arrived (it belongs to the coming frames) and the calibration.
  void reset();
  // Starts over as a freshly constructed estimator would (the weight update
  // and the dropped-sample count stay): also forgets the IMU, its last time
  // and the estimated calibration, for a stream that jumped back in time.
  void restart();

 private:
  int windowSize() const { return config_.window_size; }
  double focalLength() const;
  void loadCalibrationFromConfig();
  // Adds the frame at time t (frame.t + td) to the window: IMU interval,
  // predicted state, tracks, standstill flag. Returns the keyframe decision.
  bool appendFrame(const FeatureFrame& frame, double t, EstimatorResult* result);

  // Initialization driver (estimator_initialization.cpp).
  // Before initialization: keeps the window's frames apart and tries to
  // initialize once it is full; true when the window is initialized now.
  bool advanceInitialization(const FeatureFrame& frame, bool keyframe, EstimatorResult* result);
  bool tryInitialize(InitAttempt* attempt);
  // The oldest window frame from which the tracks stood still for
  // RestInitOptions::min_rest_s, or -1.
  int restStartSlot() const;
  bool tryInitializeFromRest(int first, InitAttempt* attempt);
  // Undoes an initialization its first solve contradicts; the window's
  // frames stay for the next attempt.
  void refuseInitialization();
  void slideBeforeInitialization(bool keyframe);

  // Problem building (estimator_residuals.cpp).
  VisualBlocks visualBlocks(bool with_td);
  // The one list of residual blocks every solve and every marginalization
  // of the oldest frame uses.
  WindowResiduals windowResiduals(ResidualScope scope, FactorStore* store);
  // Re-integrates the IMU intervals whose bias estimate moved too far from
  // their linearization point.
  void relinearizeImu();

  // Solving (estimator_solve.cpp).
  void optimize(EstimatorResult* result);
  // settling_imu_noise: a repeat of the first solve that only corrects the IMU noise.
  void solveOnce(double* solve_ms, int* num_features, WeightRound* round, bool settling_imu_noise = false);
  void updateImuNoiseScale(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& imu_blocks,
                           const std::vector<double*>& inverse_depths, bool first_solve);
  void gaugeFix(const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0);
  void visualCosts(WeightRound* round);

  // Failure detection and outliers (estimator_failure.cpp).
  // Mean reprojection error (px) of every feature in the solve, at the
  // solved states, by id (negative: could not be evaluated). One computation
  // per solve serves the failure check, the noise estimate and the outliers.
  std::map<int64_t, double> solvedFeatureErrorsPx() const;
  bool detectFailure(const std::map<int64_t, double>& errors_px, std::string* reason) const;
  double misfitLimitPx() const;
  void updateReprojectionNoise(const std::map<int64_t, double>& errors_px);
  void removeReprojectionOutliers(const std::map<int64_t, double>& errors_px);
  void removeStereoMismatches();

  // Sliding and marginalization (estimator_slide.cpp).
  void slideWindow(bool marginalize_oldest);
  // Folds the oldest frame's states and the depths anchored there into the prior.
  void marginalizeOldest();
  // Takes the second newest frame's states out of the prior before it is dropped.
  void marginalizeSecondNewest();
  void dropSecondNewest();
  // Erases the weights of features no longer tracked in the window.
  void forgetWeightsOfLostFeatures();
  WindowPoses windowPosesForFeatures() const;

  // Outputs (estimator_outputs.cpp).
  void updateLatestState();

  // Stereo visual odometry without an IMU (estimator_stereo_vo.cpp).
  // Adds the frame with a pose guess by PnP on the window's landmarks.
  bool appendVisualFrame(int slot, const FeatureFrame& frame, EstimatorResult* result);
  // Starts the window at the newest frame from its stereo depths.
  bool initializeStereo(const FeatureFrame& frame, EstimatorResult* result);
  // Also triangulates the tracks the solved poses can place.
  bool detectVisualFailure(std::string* reason);
  // The newest frame's velocity from the last two poses; remembers the pose
  // a re-initialization after a reset continues from.
  void noteVisualState();
  // Copies the newest frame's dynamicity of its tracks into the weights.
  void noteDynamicity(int slot);

  Config config_;
  EstimatorOptions options_;
  ImuNoise noise_;
  // Kept through resets: it describes the sensor, not the state.
  ImuNoiseScale imu_noise_scale_;
  double last_imu_noise_step_ = 1.0;  // factor the last solve moved its variance by
  std::unique_ptr<ceres::LossFunction> robust_loss_;
  WeightRoundFn weight_update_;

  SlidingWindow window_;
  double extrinsic_[7];
  double extrinsic1_[7];  // cam1 (stereo); a copy of cam0's in mono
  double td_block_[1];    // the solver's copy of td_
  double td_ = 0.0;
  Eigen::Vector3d gravity_;
  Eigen::Vector3d init_gyro_bias_ = Eigen::Vector3d::Zero();  // centre of the bias prior
  bool initialized_ = false;
  bool dynamicity_may_veto_ = true;  // of the newest frame
  int solves_since_init_ = 0;
  // Slow estimate of the typical mean reprojection error (px) of the solved
  // features (negative: none yet): the outlier and misfit limits grow with
  // the camera's noise.
  double reprojection_noise_px_ = -1.0;
  bool last_keyframe_ = true;
  FeatureManager features_;
  std::map<int64_t, FeatureWeightState> weights_;
  std::shared_ptr<MarginalizationPrior> prior_;  // blocks remapped to current slots

  ImuBuffer imu_;
  PropagatedState latest_;

  // Stereo visual odometry: where the next initialization puts its first
  // frame (the last solved pose, so that a reset does not move the world).
  Eigen::Vector3d visual_origin_p_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond visual_origin_q_ = Eigen::Quaterniond::Identity();

  // With an IMU: the last pose given out, and after a failure reset the pose
  // the next initialization moves its window to (oldest frame's position and
  // heading about gravity), so that the trajectory goes on from where it was
  // lost instead of starting again at the origin.
  bool last_pose_valid_ = false, resume_valid_ = false;
  Eigen::Vector3d last_pose_p_ = Eigen::Vector3d::Zero(), resume_p_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond last_pose_q_ = Eigen::Quaterniond::Identity(), resume_q_ = Eigen::Quaterniond::Identity();
  void moveWindowToResumePose();

  // For failure detection: newest pose before the solve.
  Eigen::Vector3d pre_solve_p_;
  Eigen::Quaterniond pre_solve_q_;
};

}  // namespace e2vins
