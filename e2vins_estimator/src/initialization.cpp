// Monocular VIO initialization: window SfM, then visual-inertial alignment,
// then everything expressed metrically in the gravity-aligned world.
#include "e2vins/estimator/initialization.h"

#include <cmath>
#include <exception>
#include <set>
#include <sstream>

#include "e2vins/estimator/alignment.h"
#include "e2vins/estimator/sfm.h"

namespace e2vins {
namespace {

bool validInput(const std::vector<InitFrame>& frames, const Eigen::Matrix3d& R_bc,
                const Eigen::Vector3d& t_bc, const InitOptions& options, std::string* reason) {
  if (frames.size() < 3) {
    *reason = "initialization needs at least 3 frames, got " + std::to_string(frames.size());
    return false;
  }
  if (!R_bc.allFinite() || !t_bc.allFinite() ||
      !(R_bc * R_bc.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-6) ||
      R_bc.determinant() < 0.0) {
    *reason = "initialization: R_bc/t_bc is not a finite proper rotation and translation";
    return false;
  }
  if (!(options.g_norm > 0.0) || !(options.max_reprojection_error > 0.0)) {
    *reason = "initialization: g_norm and max_reprojection_error must be positive";
    return false;
  }
  for (size_t k = 1; k < frames.size(); ++k) {
    const auto& pre = frames[k].preintegration;
    if (!pre) {
      *reason = "initialization: frame " + std::to_string(k) + " has no IMU preintegration";
      return false;
    }
    if (!(frames[k].t > frames[k - 1].t) || !(pre->sumDt() > 0.0) ||
        !std::isfinite(pre->sumDt())) {
      *reason = "initialization: frame " + std::to_string(k) +
                " has a non-increasing time or an empty preintegration";
      return false;
    }
  }
  return true;
}

SfmOptions sfmOptionsFrom(const InitOptions& options) {
  SfmOptions sfm;
  sfm.min_parallax = options.min_parallax;
  sfm.min_translation_parallax = options.min_translation_parallax;
  sfm.min_correspondences = options.min_correspondences;
  sfm.min_pnp_points = options.min_pnp_points;
  sfm.max_reprojection_error = options.max_reprojection_error;
  sfm.min_frames = options.min_frames;
  return sfm;
}

// Spread of the window's accelerations (velocity change per interval, in the
// SfM frame, so gravity is a common offset): near zero in constant-velocity
// motion, which leaves the scale unobservable.
double accelerationExcitation(const std::vector<Eigen::Quaterniond>& q_sb,
                              const std::vector<std::shared_ptr<ImuPreintegration>>& pre) {
  std::vector<Eigen::Vector3d> acc;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t k = 1; k < pre.size(); ++k) {
    acc.push_back(q_sb[k - 1] * pre[k]->deltaV() / pre[k]->sumDt());
    mean += acc.back();
  }
  if (acc.empty()) return 0.0;
  mean /= static_cast<double>(acc.size());
  double sum = 0.0;
  for (const Eigen::Vector3d& a : acc) sum += (a - mean).squaredNorm();
  return std::sqrt(sum / static_cast<double>(acc.size()));
}

bool run(const std::vector<InitFrame>& frames, const Eigen::Matrix3d& R_bc,
         const Eigen::Vector3d& t_bc, const InitOptions& options, InitResult* result,
         std::string* reason) {
  int n = static_cast<int>(frames.size());
  std::vector<std::map<int64_t, Eigen::Vector2d>> features(n);
  std::vector<std::shared_ptr<ImuPreintegration>> preintegrations(n);
  for (int k = 0; k < n; ++k) {
    features[k] = frames[k].features;
    if (k > 0) preintegrations[k] = frames[k].preintegration;
  }
  InitDiagnostics& diag = result->diagnostics;

  SfmResult sfm;
  diag.refused_at = "sfm";
  if (!solveWindowSfm(features, sfmOptionsFrom(options), &sfm, reason)) return false;
  diag.pair_parallax_px460 = sfm.pair_parallax * 460.0;
  // The oldest frames' tracks may have ended before the pair: then the rest
  // of the window is initialized alone (InitResult::first_frame).
  result->first_frame = sfm.first_frame;
  if (sfm.first_frame > 0) {
    preintegrations.erase(preintegrations.begin(), preintegrations.begin() + sfm.first_frame);
    preintegrations[0].reset();
    n -= sfm.first_frame;
    diag.frames = n;
    diag.span_s = frames.back().t - frames[sfm.first_frame].t;
  }

  const Eigen::Quaterniond q_cb(R_bc.transpose());
  std::vector<Eigen::Quaterniond> q_sb(n);
  for (int k = 0; k < n; ++k) q_sb[k] = (sfm.q_wc[k] * q_cb).normalized();

  // Twice: the second pass, after repropagation, removes the error of the
  // first-order bias correction.
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  diag.refused_at = "gyro_bias";
  for (int pass = 0; pass < 2; ++pass) {
    if (!solveGyroBias(q_sb, preintegrations, &gyro_bias, reason)) return false;
    for (int k = 1; k < n; ++k)
      preintegrations[k]->repropagate(preintegrations[k]->linearizedBa(), gyro_bias);
  }
  if (gyro_bias.cwiseAbs().maxCoeff() > options.max_gyro_bias) {
    std::ostringstream out;
    out << "gyro bias estimate " << gyro_bias.transpose() << " rad/s exceeds "
        << options.max_gyro_bias << " (visual rotations disagree with the gyroscope)";
    *reason = out.str();
    return false;
  }

  diag.acc_excitation = accelerationExcitation(q_sb, preintegrations);
  LinearAlignment alignment;
  diag.refused_at = "alignment";
  const bool aligned = alignVisualInertial(q_sb, sfm.p_wc, preintegrations, t_bc, options.g_norm,
                                           options.max_gravity_norm_error, &alignment, reason);
  if (alignment.free_gravity_norm > 0) {
    diag.free_gravity_norm = alignment.free_gravity_norm;
    diag.free_scale = alignment.free_scale;
  }
  if (!aligned) return false;
  const double s = alignment.scale;
  diag.scale = s;
  diag.scale_rel_sigma = alignment.scale_rel_sigma;
  diag.refused_at = "scale";
  if (s < options.min_scale || s > options.max_scale) {
    std::ostringstream out;
    out << "scale " << s << " outside [" << options.min_scale << ", " << options.max_scale << "]";
    *reason = out.str();
    return false;
  }
  if (!(diag.acc_excitation >= options.min_acc_excitation)) {
    std::ostringstream out;
    out.precision(3);
    out << "scale not observable: acceleration spread " << diag.acc_excitation << " m/s^2 < "
        << options.min_acc_excitation << " (constant velocity)";
    *reason = out.str();
    return false;
  }
  if (!(alignment.scale_rel_sigma <= options.max_scale_rel_sigma)) {
    std::ostringstream out;
    out.precision(3);
    out << "scale not observable: relative sigma " << alignment.scale_rel_sigma << " > "
        << options.max_scale_rel_sigma << " (acceleration spread " << diag.acc_excitation << " m/s^2)";
    *reason = out.str();
    return false;
  }
  diag.refused_at.clear();

  const Eigen::Matrix3d R_ws = gravityAlignedRotation(alignment.gravity_s, q_sb[0].toRotationMatrix());
  const Eigen::Quaterniond q_ws(R_ws);
  // Metric body positions in the SfM frame: p_b = s p_c - R_sb t_bc.
  std::vector<Eigen::Vector3d> p_sb(n);
  for (int k = 0; k < n; ++k) p_sb[k] = s * sfm.p_wc[k] - q_sb[k] * t_bc;

  result->q_wb.resize(n);
  result->p_wb.resize(n);
  result->v_wb.resize(n);
  for (int k = 0; k < n; ++k) {
    result->q_wb[k] = (q_ws * q_sb[k]).normalized();
    result->p_wb[k] = R_ws * (p_sb[k] - p_sb[0]);
    result->v_wb[k] = R_ws * alignment.v_s[k];
  }
  result->landmarks.clear();
  for (const auto& [id, point] : sfm.landmarks)
    result->landmarks[id] = R_ws * (s * point - p_sb[0]);
  result->gyro_bias = gyro_bias;
  result->gravity = Eigen::Vector3d(0.0, 0.0, options.g_norm);
  result->scale = s;
  result->sfm_reprojection_rms = sfm.reprojection_rms;
  return true;
}

}  // namespace

bool initializeMonocularVio(const std::vector<InitFrame>& frames, const Eigen::Matrix3d& R_bc,
                            const Eigen::Vector3d& t_bc, const InitOptions& options,
                            InitResult* result, std::string* reason) {
  std::string scratch;
  if (!reason) reason = &scratch;
  if (!result) {
    *reason = "initialization called without a result";
    return false;
  }
  result->diagnostics = InitDiagnostics();
  result->diagnostics.frames = static_cast<int>(frames.size());
  if (!frames.empty()) result->diagnostics.span_s = frames.back().t - frames.front().t;
  std::set<int64_t> ids;
  for (const InitFrame& f : frames)
    for (const auto& kv : f.features) ids.insert(kv.first);
  result->diagnostics.tracks = static_cast<int>(ids.size());
  result->diagnostics.refused_at = "input";
  if (!validInput(frames, R_bc, t_bc, options, reason)) return false;
  try {
    return run(frames, R_bc, t_bc, options, result, reason);
  } catch (const std::exception& e) {
    // OpenCV / Eigen assertions on degenerate data must not take the node down.
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    *reason = "initialization failed: " + what;
    return false;
  }
}

}  // namespace e2vins
