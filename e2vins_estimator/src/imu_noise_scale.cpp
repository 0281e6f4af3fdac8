#include "e2vins/estimator/imu_noise_scale.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <ceres/cost_function.h>
#include <ceres/crs_matrix.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace e2vins {

namespace {

// Column of each parameter block in the Jacobian of Problem::Evaluate.
struct ColumnLayout {
  std::vector<double*> blocks;
  int kept_columns = 0;     // the first columns; the eliminated ones follow, one each
  int total_columns = 0;
};

ColumnLayout layoutColumns(ceres::Problem& problem, const std::vector<double*>& eliminated) {
  const std::set<double*> eliminated_set(eliminated.begin(), eliminated.end());
  std::vector<double*> all;
  problem.GetParameterBlocks(&all);
  ColumnLayout layout;
  for (double* b : all) {
    if (problem.IsParameterBlockConstant(b) || eliminated_set.count(b)) continue;
    layout.blocks.push_back(b);
    layout.kept_columns += problem.ParameterBlockTangentSize(b);
  }
  layout.total_columns = layout.kept_columns;
  for (double* b : eliminated) {
    if (!problem.HasParameterBlock(b) || problem.IsParameterBlockConstant(b)) continue;
    layout.blocks.push_back(b);
    layout.total_columns += 1;
  }
  return layout;
}

}  // namespace

ResidualGroupFit residualGroupFit(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& group,
                                  const std::vector<double*>& eliminated) {
  ResidualGroupFit fit;
  if (group.empty()) return fit;
  const ColumnLayout layout = layoutColumns(problem, eliminated);
  const int K = layout.kept_columns;
  const int E = layout.total_columns - K;

  // Group blocks first: their rows are then the first group_rows rows.
  std::vector<ceres::ResidualBlockId> all;
  problem.GetResidualBlocks(&all);
  const std::set<ceres::ResidualBlockId> group_set(group.begin(), group.end());
  std::vector<ceres::ResidualBlockId> ordered(group.begin(), group.end());
  for (ceres::ResidualBlockId id : all)
    if (!group_set.count(id)) ordered.push_back(id);
  int group_rows = 0;
  for (ceres::ResidualBlockId id : group) group_rows += problem.GetCostFunctionForResidualBlock(id)->num_residuals();

  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = layout.blocks;
  options.residual_blocks = ordered;
  std::vector<double> residuals;
  ceres::CRSMatrix J;
  if (!problem.Evaluate(options, nullptr, &residuals, nullptr, &J)) return fit;

  // Normal matrix in parts: N_kk dense, N_ke dense, N_ee diagonal (the
  // eliminated blocks share no residual), and the group's own N_kk.
  Eigen::MatrixXd N_kk = Eigen::MatrixXd::Zero(K, K), G = Eigen::MatrixXd::Zero(K, K);
  Eigen::MatrixXd N_ke = Eigen::MatrixXd::Zero(K, E);
  Eigen::VectorXd N_ee = Eigen::VectorXd::Zero(E);
  for (int row = 0; row < J.num_rows; ++row) {
    const int begin = J.rows[row], end = J.rows[row + 1];
    const bool in_group = row < group_rows;
    for (int a = begin; a < end; ++a) {
      const int ca = J.cols[a];
      const double va = J.values[a];
      for (int b = begin; b < end; ++b) {
        const int cb = J.cols[b];
        const double prod = va * J.values[b];
        if (ca < K && cb < K) {
          N_kk(ca, cb) += prod;
          if (in_group) G(ca, cb) += prod;
        } else if (ca < K && cb >= K) {
          N_ke(ca, cb - K) += prod;
        } else if (ca >= K && cb == ca) {
          N_ee(ca - K) += prod;
        }
      }
    }
  }
  // Schur complement in one product (a rank-1 update per point is ~10x slower).
  const Eigen::VectorXd inv_ee = (N_ee.array() > 0).select(N_ee.cwiseInverse(), 0.0);
  N_kk.noalias() -= N_ke * inv_ee.asDiagonal() * N_ke.transpose();

  // The gauge (position, yaw) has no information: a tiny ridge keeps the
  // factorization defined, and the group has no component along it.
  const double ridge = 1e-9 * std::max(1e-12, N_kk.diagonal().maxCoeff());
  N_kk.diagonal().array() += ridge;
  const Eigen::LLT<Eigen::MatrixXd> llt(N_kk);
  if (llt.info() != Eigen::Success) return fit;
  const double absorbed = llt.solve(G).trace();

  fit.dims = group_rows;
  for (int row = 0; row < group_rows; ++row) fit.chi2 += residuals[row] * residuals[row];
  fit.redundancy = group_rows - absorbed;
  return fit;
}

double ImuNoiseScale::variance() const { return std::exp(log_variance_); }
double ImuNoiseScale::sigma() const { return std::exp(0.5 * log_variance_); }

double ImuNoiseScale::update(const ResidualGroupFit& fit, double gain) {
  if (!(fit.redundancy >= kMinRedundancy) || !(fit.chi2 > 0) || !std::isfinite(fit.chi2)) return 1.0;
  const double max_step = std::log(kMaxStepFactor);
  const double step = std::clamp(std::log(fit.chi2 / fit.redundancy), -max_step, max_step);
  const double before = log_variance_;
  log_variance_ = std::clamp(log_variance_ + gain * step, std::log(kMinScale), std::log(kMaxScale));
  return std::exp(log_variance_ - before);
}

}  // namespace e2vins
