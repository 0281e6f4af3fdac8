#include "e2vins/estimator/marginalization.h"

#include <cmath>
#include <unordered_map>

#include <Eigen/Eigenvalues>

#include "e2vins/estimator/pose_manifold.h"
#include "e2vins/estimator/so3.h"

namespace e2vins {

namespace {

constexpr int kPoseSize = 7;
int tangentSizeOf(int size) { return size == kPoseSize ? 6 : size; }

// Applies the robust loss to a linearized block the way Ceres does internally
// (Triggs et al. correction), so that the prior sees the same Hessian the
// solver saw: J <- sqrt(rho') (I - alpha r r^T / |r|^2) J, r <- sqrt(rho') / (1 - alpha) r.
void applyLoss(const ceres::LossFunction* loss, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
  if (!loss) return;
  const double sq = r->squaredNorm();
  double rho[3];
  loss->Evaluate(sq, rho);
  const double sqrt_rho1 = std::sqrt(std::max(rho[1], 0.0));
  if (sq == 0.0 || rho[2] <= 0.0) {
    *r *= sqrt_rho1;
    *J *= sqrt_rho1;
    return;
  }
  const double D = 1.0 + 2.0 * sq * rho[2] / rho[1];
  const double alpha = 1.0 - std::sqrt(std::max(D, 0.0));
  const Eigen::VectorXd r_old = *r;
  *J = sqrt_rho1 * (*J - (alpha / sq) * r_old * (r_old.transpose() * *J));
  *r = (sqrt_rho1 / (1.0 - alpha)) * r_old;
}

// Symmetric pseudo-inverse dropping eigenvalues below eps * max.
Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A, double eps) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (A + A.transpose()));
  const Eigen::VectorXd ev = es.eigenvalues();
  const double thresh = eps * std::max(ev.cwiseAbs().maxCoeff(), 1e-300);
  Eigen::VectorXd inv = (ev.array() > thresh).select(ev.cwiseInverse(), 0.0);
  return es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace

int MarginalizationPrior::tangentDim() const {
  int n = 0;
  for (int t : tangent_sizes) n += t;
  return n;
}

void Marginalizer::addResidual(const MarginalizationResidual& residual) {
  residuals_.push_back(residual);
}

bool Marginalizer::marginalize(std::shared_ptr<MarginalizationPrior>* prior_out,
                               std::string* error) {
  // Order parameter blocks: kept first, then dropped (first-seen order each),
  // so the result is deterministic.
  std::unordered_map<double*, bool> dropped;
  std::unordered_map<double*, int> size_of;
  std::vector<double*> order_kept, order_drop;
  for (const auto& res : residuals_) {
    const auto& sizes = res.cost->parameter_block_sizes();
    if (sizes.size() != res.blocks.size()) {
      *error = "marginalization: residual has " + std::to_string(res.blocks.size()) +
               " blocks, cost function expects " + std::to_string(sizes.size());
      return false;
    }
    for (size_t k = 0; k < res.blocks.size(); ++k) size_of[res.blocks[k]] = sizes[k];
    for (int d : res.drop) dropped[res.blocks[d]] = true;
  }
  std::unordered_map<double*, bool> seen;
  for (const auto& res : residuals_) {
    for (double* b : res.blocks) {
      if (seen[b]) continue;
      seen[b] = true;
      (dropped.count(b) ? order_drop : order_kept).push_back(b);
    }
  }
  if (order_kept.empty()) {
    *error = "marginalization: no parameter block is kept";
    return false;
  }
  std::unordered_map<double*, int> offset;
  int m = 0;
  for (double* b : order_kept) { offset[b] = m; m += tangentSizeOf(size_of[b]); }
  int n = 0;
  for (double* b : order_drop) { offset[b] = m + n; n += tangentSizeOf(size_of[b]); }

  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m + n, m + n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(m + n);
  for (const auto& res : residuals_) {
    const int nr = res.cost->num_residuals();
    const auto& sizes = res.cost->parameter_block_sizes();
    Eigen::VectorXd r(nr);
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jac(
        sizes.size());
    std::vector<double*> jac_ptr(sizes.size());
    for (size_t k = 0; k < sizes.size(); ++k) {
      jac[k].resize(nr, sizes[k]);
      jac_ptr[k] = jac[k].data();
    }
    if (!res.cost->Evaluate(res.blocks.data(), r.data(), jac_ptr.data()) || !r.allFinite()) {
      *error = "marginalization: a residual block failed to evaluate";
      return false;
    }
    // Stack the tangent Jacobian of this residual over its blocks.
    int cols = 0;
    for (int s : sizes) cols += tangentSizeOf(s);
    Eigen::MatrixXd J(nr, cols);
    for (size_t k = 0, c = 0; k < sizes.size(); ++k) {
      const int t = tangentSizeOf(sizes[k]);
      J.middleCols(c, t) = jac[k].leftCols(t);
      c += t;
    }
    if (!J.allFinite()) {
      *error = "marginalization: non-finite Jacobian";
      return false;
    }
    applyLoss(res.loss, &r, &J);
    for (size_t a = 0, ca = 0; a < sizes.size(); ++a) {
      const int ta = tangentSizeOf(sizes[a]);
      const int oa = offset[res.blocks[a]];
      g.segment(oa, ta) += J.middleCols(ca, ta).transpose() * r;
      for (size_t b = 0, cb = 0; b < sizes.size(); ++b) {
        const int tb = tangentSizeOf(sizes[b]);
        H.block(oa, offset[res.blocks[b]], ta, tb) +=
            J.middleCols(ca, ta).transpose() * J.middleCols(cb, tb);
        cb += tb;
      }
      ca += ta;
    }
  }

  auto prior = std::make_shared<MarginalizationPrior>();
  if (n > 0) {
    const Eigen::MatrixXd Hdd_inv = pseudoInverse(H.bottomRightCorner(n, n), 1e-12);
    const Eigen::MatrixXd Hkd_Hdd_inv = H.topRightCorner(m, n) * Hdd_inv;
    prior->H = H.topLeftCorner(m, m) - Hkd_Hdd_inv * H.bottomLeftCorner(n, m);
    prior->g = g.head(m) - Hkd_Hdd_inv * g.tail(n);
  } else {
    prior->H = H;
    prior->g = g;
  }
  prior->H = 0.5 * (prior->H + prior->H.transpose());

  // H = U S U^T  ->  J = S^1/2 U^T, r0 = S^-1/2 U^T g (only the positive part).
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(prior->H);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double thresh = 1e-10 * std::max(ev.maxCoeff(), 1e-300);
  std::vector<int> keep;
  for (int k = 0; k < ev.size(); ++k)
    if (ev(k) > thresh) keep.push_back(k);
  if (keep.empty()) {
    *error = "marginalization: prior has no information";
    return false;
  }
  const int rank = static_cast<int>(keep.size());
  prior->J.resize(rank, m);
  prior->r0.resize(rank);
  for (int k = 0; k < rank; ++k) {
    const double s = std::sqrt(ev(keep[k]));
    const Eigen::VectorXd u = es.eigenvectors().col(keep[k]);
    prior->J.row(k) = s * u.transpose();
    prior->r0(k) = u.dot(prior->g) / s;
  }
  if (!prior->J.allFinite() || !prior->r0.allFinite()) {
    *error = "marginalization: non-finite prior";
    return false;
  }
  for (double* b : order_kept) {
    const int s = size_of[b];
    prior->blocks.push_back(b);
    prior->sizes.push_back(s);
    prior->tangent_sizes.push_back(tangentSizeOf(s));
    prior->x0.emplace_back(b, b + s);
  }
  *prior_out = prior;
  residuals_.clear();
  return true;
}

MarginalizationFactor::MarginalizationFactor(std::shared_ptr<const MarginalizationPrior> prior)
    : prior_(std::move(prior)) {
  for (int s : prior_->sizes) mutable_parameter_block_sizes()->push_back(s);
  set_num_residuals(static_cast<int>(prior_->r0.size()));
}

bool MarginalizationFactor::Evaluate(double const* const* parameters, double* residuals,
                                     double** jacobians) const {
  const int m = prior_->tangentDim();
  Eigen::VectorXd dx(m);
  // d(x [-] x0)/d(tangent increment of x) per block: identity, except the
  // rotation part of a pose: Jr^-1(Log(q0^-1 q)).
  std::vector<Eigen::Matrix3d> rot_jac(prior_->blocks.size(), Eigen::Matrix3d::Identity());
  for (size_t k = 0, o = 0; k < prior_->blocks.size(); ++k) {
    const int s = prior_->sizes[k];
    const double* x = parameters[k];
    const double* x0 = prior_->x0[k].data();
    if (s == kPoseSize) {
      PoseManifold().Minus(x, x0, dx.data() + o);
      rot_jac[k] = so3::rightJacobianInverse(dx.segment<3>(o + 3));
    } else {
      for (int i = 0; i < s; ++i) dx(o + i) = x[i] - x0[i];
    }
    o += prior_->tangent_sizes[k];
  }
  const int nr = static_cast<int>(prior_->r0.size());
  Eigen::Map<Eigen::VectorXd> r(residuals, nr);
  r = prior_->r0 + prior_->J * dx;
  if (!jacobians) return true;
  for (size_t k = 0, o = 0; k < prior_->blocks.size(); ++k) {
    const int s = prior_->sizes[k];
    const int t = prior_->tangent_sizes[k];
    if (jacobians[k]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
          jacobians[k], nr, s);
      J.setZero();
      J.leftCols(t) = prior_->J.middleCols(o, t);
      if (s == kPoseSize) J.middleCols(3, 3) = prior_->J.middleCols(o + 3, 3) * rot_jac[k];
    }
    o += t;
  }
  return true;
}

}  // namespace e2vins
