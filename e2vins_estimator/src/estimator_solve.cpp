// The estimator's solve of the window: the Ceres problem over the window's
// residuals, the alternation with the dynamicity weights, the IMU noise
// correction and the gauge fix.
#include <algorithm>
#include <cmath>

#include <ceres/ceres.h>

#include "e2vins/estimator/estimator.h"
#include "e2vins/estimator/pose_manifold.h"
#include "e2vins/estimator/window_residuals.h"

namespace e2vins {
namespace {

// Frames solved after initialization before extrinsic / td may move.
constexpr int kCalibrationSettleSolves = 30;
// The first solve after initialization is repeated until the IMU noise
// correction moves the variance by less than this factor, at most this often.
constexpr double kImuNoiseSettledStep = 1.5;
constexpr int kImuNoiseSettleSolves = 6;
// Later, every this many frames: the noise changes slowly, the fit costs
// about a solve's evaluation.
constexpr int kImuNoiseUpdateEvery = 3;
// Iterations of the first solve after initialization, which pulls the
// linear alignment's states to the full visual-inertial optimum (once).
constexpr int kInitRefineIterations = 30;

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

bool allBlocksIn(const ceres::Problem& problem, const std::vector<double*>& blocks) {
  bool ok = true;
  for (double* b : blocks) ok &= problem.HasParameterBlock(b);
  return ok;
}

}  // namespace

void Estimator::optimize(EstimatorResult* result) {
  const int max_rounds = std::max(1, config_.alternating_max_iter);
  double solve_ms = 0.0;
  int rounds = 0;
  if (solves_since_init_ == 0 && config_.use_imu) {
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

  for (int k = 0; k <= window_.newest(); ++k) {
    problem.AddParameterBlock(window_.poseBlock(k), 7, &manifold);
    // Without an IMU nothing observes velocity and biases: they stay out.
    if (config_.use_imu) problem.AddParameterBlock(window_.speedBiasBlock(k), 9);
  }
  // Without gravity all six directions of the first pose are free: hold it
  // (the prior keeps the later poses tied to it).
  if (!config_.use_imu) problem.SetParameterBlockConstant(window_.poseBlock(0));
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

  relinearizeImu();
  const WindowResiduals terms = windowResiduals(ResidualScope::kWindow, &store);
  std::vector<ceres::ResidualBlockId> imu_blocks;
  for (const WindowResidual& r : terms.residuals) {
    // A prior over blocks the problem lacks cannot be used.
    if (r.kind == WindowResidual::Kind::kMarginalizationPrior && !allBlocksIn(problem, r.blocks)) continue;
    const ceres::ResidualBlockId id = problem.AddResidualBlock(r.cost, r.loss, r.blocks);
    if (r.kind == WindowResidual::Kind::kImu) imu_blocks.push_back(id);
  }
  *num_features = static_cast<int>(terms.inverse_depths.size());

  const Eigen::Vector3d p0 = window_.position(0);
  const Eigen::Quaterniond q0 = window_.rotation(0);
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
  if (round->round == 0 && initialized_ && config_.use_imu && !terms.inverse_depths.empty() &&
      (refine_init || solves_since_init_ % kImuNoiseUpdateEvery == 0))
    updateImuNoiseScale(problem, imu_blocks, terms.inverse_depths, refine_init);
  if (config_.use_imu) gaugeFix(p0, q0);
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
  const Eigen::Matrix3d R_after = window_.rotation(0).toRotationMatrix();
  Eigen::Matrix3d R_fix;
  // Near +-90 deg pitch the yaw is ill-defined: undo the whole rotation.
  if (std::abs(R_before(2, 0)) > 0.99 || std::abs(R_after(2, 0)) > 0.99)
    R_fix = R_before * R_after.transpose();
  else
    R_fix = Eigen::AngleAxisd(yawOf(R_before) - yawOf(R_after), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p0_after = window_.position(0);
  window_.transform(R_fix, p0_after, p0);
}

// The weights' view of a solve: each track's robust cost of its unweighted
// reprojection residuals at the solved states.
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

}  // namespace e2vins
