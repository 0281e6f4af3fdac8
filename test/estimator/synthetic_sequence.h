// Test helper: a synthetic VIO sequence — AnalyticMotion for the body, a
// ring of landmarks around it seen by a forward-looking VIODE-like pinhole
// camera (752x480, f = 376), noisy IMU (densities of the config) with
// constant biases, and pixel noise.
#pragma once

#include <algorithm>
#include <cmath>
#include <set>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "analytic_motion.h"
#include "e2vins/common/config.h"
#include "e2vins/common/trajectory_alignment.h"
#include "e2vins/common/types.h"

namespace e2vins_test {

struct SequenceSpec {
  double imu_rate = 200.0;
  int imu_per_frame = 20;     // 10 Hz frames
  double pixel_sigma_px = 0.5;
  bool imu_noise = true;
  Eigen::Vector3d ba{0.05, -0.03, 0.02}, bg{0.01, -0.005, 0.008};
  int num_landmarks = 800;
  double td_true = 0.0;       // image stamps lag the IMU clock: content at stamp + td_true
  int max_features = 0;       // > 0: at most this many per frame, tracked ones first (like KLT)
  unsigned seed = 9;
  double stereo_baseline = 0.0;  // > 0: a cam1 this far along cam0's x axis, observations of both
  int bad_match_every = 0;       // > 0: every n-th cam1 observation is a wrong match 15 px off
  double rest_s = 0.0;           // > 0: the body stands still until then (see AnalyticMotion)
};

class SyntheticSequence {
 public:
  explicit SyntheticSequence(const SequenceSpec& spec = {})
      : spec_(spec), motion_(9.81, spec.rest_s), rng_(spec.seed) {
    R_bc_ << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    e2vins::PinholeCamera::Params cam;
    cam.width = 752;
    cam.height = 480;
    cam.fx = cam.fy = 376;
    cam.cx = 376;
    cam.cy = 240;
    e2vins::CameraConfig cc;
    cc.model = std::make_shared<e2vins::PinholeCamera>(cam);
    cc.body_T_cam.block<3, 3>(0, 0) = R_bc_;
    cc.body_T_cam.block<3, 1>(0, 3) = t_bc_;
    config_.cameras = {cc};
    if (spec.stereo_baseline > 0) {
      e2vins::CameraConfig right = cc;
      t_bc1_ = t_bc_ + R_bc_ * Eigen::Vector3d(spec.stereo_baseline, 0, 0);
      right.body_T_cam.block<3, 1>(0, 3) = t_bc1_;
      config_.cameras.push_back(right);
      config_.num_of_cam = 2;
    }
    config_.image_width = 752;
    config_.image_height = 480;
    config_.acc_n = 0.02;
    config_.gyr_n = 0.002;
    config_.acc_w = 1e-4;
    config_.gyr_w = 1e-5;
    config_.imu_noise_convention = e2vins::ImuNoiseConvention::kContinuous;  // as drawn below
    config_.max_solver_time = 10.0;  // iterations bound the solve, not the clock
    config_.max_num_iterations = 8;
    config_.dynamicity_mode = e2vins::DynamicityMode::kOff;
    std::mt19937 lm_rng(4);
    std::uniform_real_distribution<double> ang(-M_PI, M_PI), rad(6.0, 12.0), z(-3.0, 3.0);
    for (int k = 0; k < spec.num_landmarks; ++k) {
      const double a = ang(lm_rng), r = rad(lm_rng);
      landmarks_.emplace_back(r * std::cos(a), r * std::sin(a), z(lm_rng));
    }
  }

  e2vins::Config& config() { return config_; }
  const AnalyticMotion& motion() const { return motion_; }
  const Eigen::Matrix3d& R_bc() const { return R_bc_; }
  const Eigen::Vector3d& t_bc() const { return t_bc_; }
  double imuDt() const { return 1.0 / spec_.imu_rate; }
  const SequenceSpec& spec() const { return spec_; }

  e2vins::ImuSample imu(int k) {
    const double t = k * imuDt();
    e2vins::ImuSample m = spec_.imu_noise ? motion_.imu(t, spec_.ba, spec_.bg) : motion_.imu(t);
    if (spec_.imu_noise) {
      for (int i = 0; i < 3; ++i) {
        m.acc[i] += unit_(rng_) * config_.acc_n / std::sqrt(imuDt());
        m.gyr[i] += unit_(rng_) * config_.gyr_n / std::sqrt(imuDt());
      }
    }
    return m;
  }
  bool isFrame(int k) const { return k % spec_.imu_per_frame == 0; }

  // The frame stamped t (camera clock); its content is the scene at IMU time
  // t + td_true. Feature velocities by central differences of the projection.
  e2vins::FeatureFrame frame(double t) {
    const double sigma = spec_.pixel_sigma_px / 376.0;
    const double h = 1e-3;
    e2vins::FeatureFrame f;
    f.t = t;
    for (size_t id = 0; id < landmarks_.size(); ++id) {
      Eigen::Vector2d xy, xy_plus, xy_minus;
      if (!project(id, t + spec_.td_true, &xy)) continue;
      e2vins::FeatureObservation o;
      o.id = static_cast<int64_t>(id);
      if (project(id, t + spec_.td_true + h, &xy_plus) && project(id, t + spec_.td_true - h, &xy_minus)) {
        o.vx = (xy_plus.x() - xy_minus.x()) / (2 * h);
        o.vy = (xy_plus.y() - xy_minus.y()) / (2 * h);
      }
      o.x = xy.x() + sigma * unit_(rng_);
      o.y = xy.y() + sigma * unit_(rng_);
      o.u = 376 * o.x + 376;
      o.v = 376 * o.y + 240;
      f.features.push_back(o);
    }
    if (spec_.max_features > 0 && static_cast<int>(f.features.size()) > spec_.max_features) {
      std::stable_partition(f.features.begin(), f.features.end(),
                            [&](const e2vins::FeatureObservation& o) { return previous_.count(o.id) > 0; });
      f.features.resize(spec_.max_features);
    }
    previous_.clear();
    for (const auto& o : f.features) previous_.insert(o.id);
    if (spec_.stereo_baseline > 0) addRightObservations(t + spec_.td_true, sigma, &f);
    return f;
  }

 private:
  // cam1 observations (same ids) of the cam0 features that cam1 sees too.
  void addRightObservations(double t, double sigma, e2vins::FeatureFrame* f) {
    const size_t left_count = f->features.size();
    for (size_t k = 0; k < left_count; ++k) {
      Eigen::Vector2d xy;
      if (!project(static_cast<size_t>(f->features[k].id), t, &xy, t_bc1_)) continue;
      e2vins::FeatureObservation o = f->features[k];
      o.camera = 1;
      o.vx = o.vy = 0.0;
      o.x = xy.x() + sigma * unit_(rng_);
      o.y = xy.y() + sigma * unit_(rng_);
      if (spec_.bad_match_every > 0 && ++right_count_ % spec_.bad_match_every == 0) o.x += 15.0 / 376.0;
      o.u = 376 * o.x + 376;
      o.v = 376 * o.y + 240;
      f->features.push_back(o);
    }
  }

  bool project(size_t id, double t, Eigen::Vector2d* xy) const { return project(id, t, xy, t_bc_); }
  bool project(size_t id, double t, Eigen::Vector2d* xy, const Eigen::Vector3d& t_bc) const {
    const MotionState st = motion_.at(t);
    const Eigen::Vector3d P_b = st.q.conjugate() * (landmarks_[id] - st.p);
    const Eigen::Vector3d P_c = R_bc_.transpose() * (P_b - t_bc);
    if (P_c.z() < 0.5) return false;
    *xy = P_c.head<2>() / P_c.z();
    return std::abs(xy->x()) <= 0.95 && std::abs(xy->y()) <= 0.6;
  }

  SequenceSpec spec_;
  e2vins::Config config_;
  AnalyticMotion motion_;
  Eigen::Matrix3d R_bc_;
  Eigen::Vector3d t_bc_{0.05, 0.0, 0.02};
  Eigen::Vector3d t_bc1_ = t_bc_;
  int64_t right_count_ = 0;
  std::vector<Eigen::Vector3d> landmarks_;
  std::set<int64_t> previous_;
  std::mt19937 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
};

// RMSE of positions after the best rigid (rotation + translation) alignment.
inline double alignedRmse(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt) {
  return e2vins::alignedPositionRmse(e2vins::alignPositions(est, gt, e2vins::AlignmentKind::kRigid), est, gt);
}

// Size of the estimate relative to the truth (1 = metric) by the scale of
// the best similarity alignment; unlike path lengths, noise does not bias it.
inline double similarityScale(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt) {
  return 1.0 / e2vins::alignPositions(est, gt, e2vins::AlignmentKind::kSimilarity).scale;
}

}  // namespace e2vins_test
