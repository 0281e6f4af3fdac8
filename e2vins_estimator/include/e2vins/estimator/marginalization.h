// Schur-complement marginalization into a linear prior.
//
// Usage: add every residual block touching a state to drop (with the indices
// of its parameter blocks to drop), call marginalize(), then build a
// MarginalizationFactor over the kept blocks (possibly at new addresses after
// the window shifts, see MarginalizationPrior::keptBlocks()).
//
// Parameter blocks of ambient size 7 are poses (PoseManifold, 6 tangent); all
// others are Euclidean. Factor Jacobians must follow the pose tangent
// convention of pose_manifold.h.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <Eigen/Core>

namespace e2vins {

struct MarginalizationResidual {
  const ceres::CostFunction* cost = nullptr;  // not owned; must be alive until marginalize()
  const ceres::LossFunction* loss = nullptr;  // may be null
  std::vector<double*> blocks;
  std::vector<int> drop;  // indices into blocks of those to marginalize out
};

// The linear prior r(x) = r0 + J (x [-] x0) left by a marginalization.
struct MarginalizationPrior {
  std::vector<double*> blocks;           // kept blocks at linearization time
  std::vector<int> sizes, tangent_sizes;
  std::vector<std::vector<double>> x0;   // their values at linearization
  Eigen::MatrixXd J;                     // rank x sum(tangent_sizes)
  Eigen::VectorXd r0;                    // rank
  // Gauss-Newton Hessian and gradient of what was replaced (J^T J, J^T r0).
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  int tangentDim() const;
};

class Marginalizer {
 public:
  void addResidual(const MarginalizationResidual& residual);
  // Linearizes, Schur-complements, factorizes. Returns false with *error when
  // nothing is kept, a residual fails to evaluate or values are not finite.
  bool marginalize(std::shared_ptr<MarginalizationPrior>* prior, std::string* error);

 private:
  std::vector<MarginalizationResidual> residuals_;
};

// Cost of a MarginalizationPrior. `blocks` are where the kept blocks live now
// (same order and sizes as prior->blocks).
class MarginalizationFactor : public ceres::CostFunction {
 public:
  explicit MarginalizationFactor(std::shared_ptr<const MarginalizationPrior> prior);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::shared_ptr<const MarginalizationPrior> prior_;
};

}  // namespace e2vins
