// Global bundle adjustment of the initialization window SfM.
#include "e2vins/estimator/sfm_bundle_adjustment.h"

#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include <Eigen/Geometry>
#include <ceres/ceres.h>
#include <ceres/manifold.h>
#include <ceres/sphere_manifold.h>

namespace e2vins {
namespace {

// Residual in units of ~1/3 of the outlier gate so the Huber kernel and the
// solver tolerances see values of order one.
struct ReprojectionCost {
  ReprojectionCost(const Eigen::Vector2d& observation, double sigma)
      : observation(observation), inv_sigma(1.0 / sigma) {}

  template <typename T>
  bool operator()(const T* q_cw, const T* t_cw, const T* point, T* residual) const {
    Eigen::Map<const Eigen::Quaternion<T>> q(q_cw);
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(t_cw);
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> p(point);
    const Eigen::Matrix<T, 3, 1> pc = q * p + t;
    // A point swinging behind the camera makes the step invalid, not a huge cost.
    if (pc.z() < T(1e-9)) return false;
    residual[0] = (pc.x() / pc.z() - T(observation.x())) * T(inv_sigma);
    residual[1] = (pc.y() / pc.z() - T(observation.y())) * T(inv_sigma);
    return true;
  }

  Eigen::Vector2d observation;
  double inv_sigma;
};

using Rejected = std::set<std::pair<int, int64_t>>;

bool solveOnce(const std::vector<std::map<int64_t, Eigen::Vector2d>>& frames, int reference_frame,
               int latest_frame, const SfmOptions& options, const Rejected& rejected,
               std::vector<SfmPose>* poses, std::map<int64_t, Eigen::Vector3d>* landmarks,
               std::string* reason) {
  const double sigma = options.max_reprojection_error / 3.0;
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::EigenQuaternionManifold quaternion_manifold;
  ceres::SphereManifold<3> sphere_manifold;
  ceres::HuberLoss loss(1.0);

  int residuals = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    SfmPose& pose = (*poses)[k];
    if (!pose.solved) continue;
    for (const auto& [id, obs] : frames[k]) {
      auto it = landmarks->find(id);
      if (it == landmarks->end() || rejected.count({static_cast<int>(k), id})) continue;
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 4, 3, 3>(
              new ReprojectionCost(obs, sigma)),
          &loss, pose.q_cw, pose.t_cw, it->second.data());
      ++residuals;
    }
  }
  if (residuals == 0) {
    *reason = "SfM bundle adjustment has no observations";
    return false;
  }
  for (size_t k = 0; k < frames.size(); ++k) {
    SfmPose& pose = (*poses)[k];
    if (!pose.solved || !problem.HasParameterBlock(pose.q_cw)) continue;
    problem.SetManifold(pose.q_cw, &quaternion_manifold);
    if (static_cast<int>(k) == reference_frame) {
      problem.SetParameterBlockConstant(pose.q_cw);
      problem.SetParameterBlockConstant(pose.t_cw);
    } else if (static_cast<int>(k) == latest_frame) {
      problem.SetManifold(pose.t_cw, &sphere_manifold);
    }
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.max_num_iterations = options.ba_max_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (summary.termination_type == ceres::FAILURE || !std::isfinite(summary.final_cost)) {
    *reason = "SfM bundle adjustment failed: " + summary.message;
    return false;
  }
  return true;
}

}  // namespace

double sfmReprojectionError(const SfmPose& pose, const Eigen::Vector3d& point,
                            const Eigen::Vector2d& observation) {
  const Eigen::Map<const Eigen::Quaterniond> q(pose.q_cw);
  const Eigen::Map<const Eigen::Vector3d> t(pose.t_cw);
  const Eigen::Vector3d pc = q * point + t;
  if (!(pc.z() > 1e-9)) return std::numeric_limits<double>::infinity();
  return (pc.head<2>() / pc.z() - observation).norm();
}

bool bundleAdjustWindow(const std::vector<std::map<int64_t, Eigen::Vector2d>>& frames,
                        int reference_frame, int latest_frame, const SfmOptions& options,
                        std::vector<SfmPose>* poses, std::map<int64_t, Eigen::Vector3d>* landmarks,
                        SfmBundleStats* stats, std::string* reason) {
  Rejected rejected;
  // Two rounds: the second one without the observations the first exposed.
  for (int round = 0; round < 2; ++round) {
    if (!solveOnce(frames, reference_frame, latest_frame, options, rejected, poses, landmarks,
                   reason))
      return false;
    for (auto& pose : *poses) Eigen::Map<Eigen::Quaterniond>(pose.q_cw).normalize();

    size_t rejected_before = rejected.size();
    std::map<int64_t, int> views;
    for (size_t k = 0; k < frames.size(); ++k) {
      if (!(*poses)[k].solved) continue;
      for (const auto& [id, obs] : frames[k]) {
        auto it = landmarks->find(id);
        if (it == landmarks->end() || rejected.count({static_cast<int>(k), id})) continue;
        if (sfmReprojectionError((*poses)[k], it->second, obs) > options.max_reprojection_error)
          rejected.insert({static_cast<int>(k), id});
        else
          ++views[id];
      }
    }
    for (auto it = landmarks->begin(); it != landmarks->end();) {
      if (views[it->first] < 2)
        it = landmarks->erase(it);
      else
        ++it;
    }
    if (rejected.size() == rejected_before) break;
  }

  double sum_sq = 0.0;
  int count = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    if (!(*poses)[k].solved) continue;
    for (const auto& [id, obs] : frames[k]) {
      auto it = landmarks->find(id);
      if (it == landmarks->end() || rejected.count({static_cast<int>(k), id})) continue;
      const double e = sfmReprojectionError((*poses)[k], it->second, obs);
      sum_sq += e * e;
      ++count;
    }
  }
  stats->num_observations = count;
  stats->num_rejected = static_cast<int>(rejected.size());
  stats->reprojection_rms = count > 0 ? std::sqrt(sum_sq / count) : 0.0;
  return true;
}

}  // namespace e2vins
