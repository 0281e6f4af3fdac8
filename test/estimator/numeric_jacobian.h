// Test helper: tangent-space Jacobians of a cost function by central
// differences through each block's Plus, and the analytic ones mapped through
// PlusJacobian, for comparing the two.
#pragma once

#include <vector>

#include <ceres/cost_function.h>
#include <ceres/manifold.h>
#include <Eigen/Core>

namespace e2vins_test {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// manifolds[k] may be null (Euclidean block).
inline std::vector<Eigen::MatrixXd> analyticTangentJacobians(
    const ceres::CostFunction& cost, std::vector<std::vector<double>> blocks,
    const std::vector<const ceres::Manifold*>& manifolds) {
  const int nr = cost.num_residuals();
  const auto& sizes = cost.parameter_block_sizes();
  std::vector<double*> ptrs;
  for (auto& b : blocks) ptrs.push_back(b.data());
  std::vector<RowMatrix> jac(sizes.size());
  std::vector<double*> jptr;
  for (size_t k = 0; k < sizes.size(); ++k) {
    jac[k].resize(nr, sizes[k]);
    jptr.push_back(jac[k].data());
  }
  Eigen::VectorXd r(nr);
  cost.Evaluate(ptrs.data(), r.data(), jptr.data());
  std::vector<Eigen::MatrixXd> out;
  for (size_t k = 0; k < sizes.size(); ++k) {
    if (!manifolds[k]) {
      out.push_back(jac[k]);
      continue;
    }
    RowMatrix P(sizes[k], manifolds[k]->TangentSize());
    manifolds[k]->PlusJacobian(ptrs[k], P.data());
    out.push_back(jac[k] * P);
  }
  return out;
}

inline std::vector<Eigen::MatrixXd> numericTangentJacobians(
    const ceres::CostFunction& cost, const std::vector<std::vector<double>>& blocks,
    const std::vector<const ceres::Manifold*>& manifolds, double h = 1e-6) {
  const int nr = cost.num_residuals();
  std::vector<Eigen::MatrixXd> out;
  for (size_t k = 0; k < blocks.size(); ++k) {
    const int tangent = manifolds[k] ? manifolds[k]->TangentSize() : static_cast<int>(blocks[k].size());
    Eigen::MatrixXd J(nr, tangent);
    for (int c = 0; c < tangent; ++c) {
      Eigen::VectorXd rs[2];
      for (int s = 0; s < 2; ++s) {
        std::vector<std::vector<double>> pert = blocks;
        Eigen::VectorXd d = Eigen::VectorXd::Zero(tangent);
        d(c) = (s == 0 ? h : -h);
        if (manifolds[k]) {
          manifolds[k]->Plus(blocks[k].data(), d.data(), pert[k].data());
        } else {
          pert[k][c] += d(c);
        }
        std::vector<double*> ptrs;
        for (auto& b : pert) ptrs.push_back(b.data());
        rs[s].resize(nr);
        cost.Evaluate(ptrs.data(), rs[s].data(), nullptr);
      }
      J.col(c) = (rs[0] - rs[1]) / (2 * h);
    }
    out.push_back(J);
  }
  return out;
}

// max |A - N| / max(1, max |N|) over all blocks.
inline double jacobianRelativeError(const std::vector<Eigen::MatrixXd>& a,
                                    const std::vector<Eigen::MatrixXd>& n) {
  double worst = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const double scale = std::max(1.0, n[k].cwiseAbs().maxCoeff());
    worst = std::max(worst, (a[k] - n[k]).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

}  // namespace e2vins_test
