#include "e2vins/estimator/marginalization.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <Eigen/Cholesky>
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

// Inverse of the dropped block: Cholesky when it is positive definite (the
// usual case), else a pseudo-inverse dropping eigenvalues below eps * max.
Eigen::MatrixXd robustInverse(const Eigen::MatrixXd& A, double eps) {
  const Eigen::MatrixXd S = 0.5 * (A + A.transpose());
  Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() == Eigen::Success) {
    const double min_diag = llt.matrixLLT().diagonal().minCoeff();
    const double max_diag = llt.matrixLLT().diagonal().maxCoeff();
    if (min_diag > std::sqrt(eps) * max_diag)
      return llt.solve(Eigen::MatrixXd::Identity(A.rows(), A.cols()));
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double thresh = eps * std::max(ev.cwiseAbs().maxCoeff(), 1e-300);
  Eigen::VectorXd inv = (ev.array() > thresh).select(ev.cwiseInverse(), 0.0);
  return es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

// Eliminates the trailing scalar dropped blocks of H (those not coupled to
// each other, e.g. the inverse depths of different features) by rank-one
// Schur updates over their non-zero couplings only; *n shrinks accordingly.
// A scalar without information (tiny diagonal) is simply dropped, which is
// what the pseudo-inverse would do.
void eliminateScalarBlocks(int m, const std::vector<double*>& order_drop,
                           const std::unordered_map<double*, int>& size_of,
                           const std::unordered_map<double*, int>& offset, Eigen::MatrixXd* H_io,
                           Eigen::VectorXd* g_io, int* n) {
  Eigen::MatrixXd& H = *H_io;
  Eigen::VectorXd& g = *g_io;
  int first_scalar = m + *n;
  for (auto it = order_drop.rbegin(); it != order_drop.rend(); ++it) {
    if (tangentSizeOf(size_of.at(*it)) != 1) break;
    first_scalar = offset.at(*it);
  }
  const int end = m + *n;
  // Scalars must be mutually uncoupled for one-by-one elimination to be exact.
  for (int a = first_scalar; a < end; ++a)
    for (int b = a + 1; b < end; ++b)
      if (H(a, b) != 0.0) return;
  if (first_scalar == end) return;
  const double max_diag = H.diagonal().segment(first_scalar, end - first_scalar).cwiseAbs().maxCoeff();
  std::vector<int> nz;
  for (int s = first_scalar; s < end; ++s) {
    const double d = H(s, s);
    if (!(d > 1e-12 * max_diag) || d <= 0.0) continue;
    nz.clear();
    for (int i = 0; i < first_scalar; ++i)
      if (H(i, s) != 0.0) nz.push_back(i);
    for (int i : nz) {
      const double his = H(i, s) / d;
      g(i) -= his * g(s);
      for (int j : nz) H(i, j) -= his * H(s, j);
    }
  }
  *n = first_scalar - m;
}

// Square root of the positive semi-definite prior: J, r0 with J^T J = H and
// J^T r0 = g, dropping the directions without information (e.g. global
// position and yaw). Pivoted LDL^T, H = P^T L D L^T P, gives J = D^1/2 L^T P
// and r0 = D^-1/2 L^-1 P g cheaply; when it reports a numerical problem the
// eigen-decomposition H = U S U^T (J = S^1/2 U^T) is used instead.
bool squareRootFactor(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, Eigen::MatrixXd* J,
                      Eigen::VectorXd* r0) {
  const int m = static_cast<int>(H.rows());
  std::vector<int> keep;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(H);
  if (ldlt.info() == Eigen::Success) {
    const Eigen::VectorXd D = ldlt.vectorD();
    const double thresh = 1e-12 * std::max(D.maxCoeff(), 1e-300);
    for (int k = 0; k < D.size(); ++k)
      if (D(k) > thresh) keep.push_back(k);
    if (keep.empty()) return false;
    const Eigen::MatrixXd P = ldlt.transpositionsP() * Eigen::MatrixXd::Identity(m, m);
    const Eigen::MatrixXd LtP = Eigen::MatrixXd(ldlt.matrixL()).transpose() * P;
    const Eigen::VectorXd Linv_Pg = ldlt.matrixL().solve(ldlt.transpositionsP() * g);
    J->resize(keep.size(), m);
    r0->resize(keep.size());
    for (size_t k = 0; k < keep.size(); ++k) {
      const double s = std::sqrt(D(keep[k]));
      J->row(k) = s * LtP.row(keep[k]);
      (*r0)(k) = Linv_Pg(keep[k]) / s;
    }
    return true;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double thresh = 1e-10 * std::max(ev.maxCoeff(), 1e-300);
  for (int k = 0; k < ev.size(); ++k)
    if (ev(k) > thresh) keep.push_back(k);
  if (keep.empty()) return false;
  J->resize(keep.size(), m);
  r0->resize(keep.size());
  for (size_t k = 0; k < keep.size(); ++k) {
    const double s = std::sqrt(ev(keep[k]));
    const Eigen::VectorXd u = es.eigenvectors().col(keep[k]);
    J->row(k) = s * u.transpose();
    (*r0)(k) = u.dot(g) / s;
  }
  return true;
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
  // Dropped blocks: the larger ones first, scalar ones (inverse depths) last,
  // so the scalars can be eliminated one by one from the bottom.
  std::stable_partition(order_drop.begin(), order_drop.end(),
                        [&](double* b) { return tangentSizeOf(size_of[b]) > 1; });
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
    // One small product per residual, scattered block by block into H.
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd Jtr = J.transpose() * r;
    for (size_t a = 0, ca = 0; a < sizes.size(); ++a) {
      const int ta = tangentSizeOf(sizes[a]);
      const int oa = offset[res.blocks[a]];
      g.segment(oa, ta) += Jtr.segment(ca, ta);
      for (size_t b = 0, cb = 0; b < sizes.size(); ++b) {
        const int tb = tangentSizeOf(sizes[b]);
        H.block(oa, offset[res.blocks[b]], ta, tb) += JtJ.block(ca, cb, ta, tb);
        cb += tb;
      }
      ca += ta;
    }
  }

  auto prior = std::make_shared<MarginalizationPrior>();
  eliminateScalarBlocks(m, order_drop, size_of, offset, &H, &g, &n);
  if (n > 0) {
    const Eigen::MatrixXd Hdd_inv = robustInverse(H.block(m, m, n, n), 1e-12);
    const Eigen::MatrixXd Hkd_Hdd_inv = H.block(0, m, m, n) * Hdd_inv;
    prior->H = H.topLeftCorner(m, m) - Hkd_Hdd_inv * H.block(m, 0, n, m);
    prior->g = g.head(m) - Hkd_Hdd_inv * g.segment(m, n);
  } else {
    prior->H = H.topLeftCorner(m, m);
    prior->g = g.head(m);
  }
  prior->H = 0.5 * (prior->H + prior->H.transpose());

  if (!squareRootFactor(prior->H, prior->g, &prior->J, &prior->r0)) {
    *error = "marginalization: prior has no information";
    return false;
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
