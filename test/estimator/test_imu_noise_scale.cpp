// The IMU noise correction: the redundancy of a residual group against a
// brute-force dense computation and a closed form, and the smoothed update.
#include <cmath>
#include <memory>
#include <vector>

#include <ceres/ceres.h>
#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "e2vins/estimator/imu_noise_scale.h"

using e2vins::ImuNoiseScale;
using e2vins::ResidualGroupFit;
using e2vins::residualGroupFit;

namespace {

// w * (a . x - z) over the blocks given (sizes of x's blocks in `sizes`).
class LinearResidual : public ceres::CostFunction {
 public:
  LinearResidual(std::vector<std::vector<double>> a, double z, double w) : a_(std::move(a)), z_(z), w_(w) {
    set_num_residuals(1);
    for (const auto& block : a_) mutable_parameter_block_sizes()->push_back(static_cast<int>(block.size()));
  }
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    double sum = -z_;
    for (size_t b = 0; b < a_.size(); ++b)
      for (size_t i = 0; i < a_[b].size(); ++i) sum += a_[b][i] * x[b][i];
    r[0] = w_ * sum;
    if (J)
      for (size_t b = 0; b < a_.size(); ++b)
        if (J[b])
          for (size_t i = 0; i < a_[b].size(); ++i) J[b][i] = w_ * a_[b][i];
    return true;
  }

 private:
  std::vector<std::vector<double>> a_;
  double z_, w_;
};

// tr(N^-1 N_group) from the dense Jacobian of every non-constant block.
double bruteForceRedundancy(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& group) {
  std::vector<ceres::ResidualBlockId> all;
  problem.GetResidualBlocks(&all);
  std::vector<ceres::ResidualBlockId> ordered(group);
  for (auto id : all)
    if (std::find(group.begin(), group.end(), id) == group.end()) ordered.push_back(id);
  ceres::Problem::EvaluateOptions options;
  options.residual_blocks = ordered;
  ceres::CRSMatrix crs;
  problem.Evaluate(options, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  const int group_rows = static_cast<int>(group.size());
  const Eigen::MatrixXd N = J.transpose() * J;
  const Eigen::MatrixXd Jg = J.topRows(group_rows);
  return group_rows - (Jg * N.ldlt().solve(Jg.transpose())).trace();
}

}  // namespace

// One unknown measured by group A (n_a times, weight w_a) and group B:
// A's redundancy is n_a - n_a w_a^2 / (n_a w_a^2 + n_b w_b^2).
TEST(ResidualGroupFit, RedundancyOfTwoGroupsMeasuringOneUnknownIsTheClosedForm) {
  double x[1] = {0.3};
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> group_a;
  const double w_a = 2.0, w_b = 0.5;
  const std::vector<double> z_a = {1.0, 1.2, 0.7, 0.9, 1.4}, z_b = {0.2, 1.8, 1.1};
  for (double z : z_a) group_a.push_back(problem.AddResidualBlock(new LinearResidual({{1.0}}, z, w_a), nullptr, x));
  for (double z : z_b) problem.AddResidualBlock(new LinearResidual({{1.0}}, z, w_b), nullptr, x);
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  const ResidualGroupFit fit = residualGroupFit(problem, group_a, {});
  const double na = 5, nb = 3;
  EXPECT_NEAR(fit.redundancy, na - na * w_a * w_a / (na * w_a * w_a + nb * w_b * w_b), 1e-6);
  double chi2 = 0;
  for (double z : z_a) chi2 += w_a * w_a * (x[0] - z) * (x[0] - z);
  EXPECT_NEAR(fit.chi2, chi2, 1e-12);
  EXPECT_EQ(fit.dims, 5);
}

// A pose-like block, points of one parameter each seen by the other group,
// and a constant block: eliminating the points by their Schur complement
// gives the dense answer.
TEST(ResidualGroupFit, EliminatingPointsGivesTheDenseRedundancy) {
  double pose[3] = {0.1, -0.2, 0.3}, fixed[2] = {1.0, 2.0};
  std::vector<double> points(12, 0.5);
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> group;
  group.push_back(problem.AddResidualBlock(new LinearResidual({{1, 0, 0}}, 0.2, 3.0), nullptr, pose));
  group.push_back(problem.AddResidualBlock(new LinearResidual({{1, 1, 0}}, -0.1, 2.0), nullptr, pose));
  group.push_back(problem.AddResidualBlock(new LinearResidual({{0, 1, -1}, {0.5, 1}}, 0.4, 1.5), nullptr, pose, fixed));
  problem.SetParameterBlockConstant(fixed);
  std::vector<double*> eliminated;
  for (size_t j = 0; j < points.size(); ++j) {
    double* y = &points[j];
    eliminated.push_back(y);
    const double c = 0.1 * static_cast<double>(j);
    problem.AddResidualBlock(new LinearResidual({{1.0}}, c, 1.0), nullptr, y);
    problem.AddResidualBlock(new LinearResidual({{1.0}, {0.3 * c, 1.0 - c, 0.2}}, c + 0.5, 0.8), nullptr, y, pose);
    problem.AddResidualBlock(new LinearResidual({{1.0}, {-c, 0.4, 1.0}}, 0.1 - c, 1.2), nullptr, y, pose);
  }
  const ResidualGroupFit schur = residualGroupFit(problem, group, eliminated);
  const ResidualGroupFit dense = residualGroupFit(problem, group, {});
  const double brute = bruteForceRedundancy(problem, group);
  EXPECT_NEAR(schur.redundancy, brute, 1e-7);
  EXPECT_NEAR(dense.redundancy, brute, 1e-7);
  EXPECT_GT(brute, 0.05);
  EXPECT_LT(brute, 2.95);
  EXPECT_NEAR(schur.chi2, dense.chi2, 1e-12);
}

// Fed the chi-square a group with a true variance factor would give at the
// current weights, the scale settles on that factor, in both directions.
TEST(ImuNoiseScale, SettlesOnTheTrueFactorAndIgnoresFitsWithoutRedundancy) {
  for (double truth : {400.0, 1.0 / 400.0, 1.0}) {
    ImuNoiseScale scale;
    for (int k = 0; k < 200; ++k) {
      ResidualGroupFit fit;
      fit.dims = 150;
      fit.redundancy = 40;
      fit.chi2 = fit.redundancy * truth / scale.variance();
      const double moved = scale.update(fit);
      EXPECT_LE(moved, std::pow(ImuNoiseScale::kMaxStepFactor, ImuNoiseScale::kGain) + 1e-12);
      EXPECT_GE(moved, std::pow(ImuNoiseScale::kMaxStepFactor, -ImuNoiseScale::kGain) - 1e-12);
    }
    EXPECT_NEAR(std::log(scale.variance()), std::log(truth), 1e-3) << "truth " << truth;
    EXPECT_NEAR(scale.sigma(), std::sqrt(scale.variance()), 1e-12);
  }
  ImuNoiseScale scale;
  ResidualGroupFit no_redundancy;
  no_redundancy.chi2 = 100;
  no_redundancy.redundancy = 0.5 * ImuNoiseScale::kMinRedundancy;
  EXPECT_EQ(scale.update(no_redundancy), 1.0);
  EXPECT_EQ(scale.variance(), 1.0);
  ResidualGroupFit huge;
  huge.chi2 = 1e30;
  huge.redundancy = 10;
  for (int k = 0; k < 500; ++k) scale.update(huge, 1.0);
  EXPECT_NEAR(scale.variance(), ImuNoiseScale::kMaxScale, 1e-6 * ImuNoiseScale::kMaxScale);
}
