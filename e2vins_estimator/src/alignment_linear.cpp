// Velocities, gravity and metric scale from the SfM window and the
// preintegrated IMU, first with free gravity, then on its tangent space.
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "e2vins/estimator/alignment.h"

namespace e2vins {
namespace {

// Stacks, per consecutive frame pair, the position and velocity constraints
//   s (p_j - p_i) - dt v_i + dt^2/2 g = R_i dP + (R_j - R_i) t_bc
//   v_j - v_i + dt g                  = R_i dV
// with g = g0 + G w (G: gravity columns, 3 for free gravity, 2 tangent ones).
// Unknowns: [v_0 .. v_{n-1}, w, s].
void stack(const std::vector<Eigen::Quaterniond>& q_sb, const std::vector<Eigen::Vector3d>& p_sc,
           const std::vector<std::shared_ptr<ImuPreintegration>>& pre, const Eigen::Vector3d& t_bc,
           const Eigen::Vector3d& g0, const Eigen::MatrixXd& G, Eigen::MatrixXd* A,
           Eigen::VectorXd* b) {
  const int n = static_cast<int>(q_sb.size());
  const int ng = static_cast<int>(G.cols());
  A->setZero(6 * (n - 1), 3 * n + ng + 1);
  b->setZero(6 * (n - 1));
  for (int j = 1; j < n; ++j) {
    const int i = j - 1, row = 6 * i;
    const double dt = pre[j]->sumDt();
    const Eigen::Matrix3d Ri = q_sb[i].toRotationMatrix(), Rj = q_sb[j].toRotationMatrix();
    A->block<3, 3>(row, 3 * i) = -dt * Eigen::Matrix3d::Identity();
    A->block(row, 3 * n, 3, ng) = 0.5 * dt * dt * G;
    A->block<3, 1>(row, 3 * n + ng) = p_sc[j] - p_sc[i];
    b->segment<3>(row) = Ri * pre[j]->deltaP() + (Rj - Ri) * t_bc - 0.5 * dt * dt * g0;
    A->block<3, 3>(row + 3, 3 * i) = -Eigen::Matrix3d::Identity();
    A->block<3, 3>(row + 3, 3 * j) = Eigen::Matrix3d::Identity();
    A->block(row + 3, 3 * n, 3, ng) = dt * G;
    b->segment<3>(row + 3) = Ri * pre[j]->deltaV() - dt * g0;
  }
}

// Relative standard deviation of the last unknown (the scale) of the plain
// least-squares solution x of A x = b, from its own residuals (the stated
// IMU noise is not trusted). Two noise sources: the velocity rows carry
// independent IMU error; the position rows the error of the SfM positions,
// which enters as a difference of consecutive frames' errors, so row j and
// row j+1 share one frame's error (covariance -1/2 of a row's variance).
// Variance of the scale: the sandwich (A'A)^-1 A' S A (A'A)^-1.
double scaleRelativeSigma(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& x) {
  const int rows = static_cast<int>(A.rows()), last = static_cast<int>(A.cols()) - 1;
  const int intervals = rows / 6;
  const Eigen::VectorXd r = A * x - b;
  const double dof = 0.5 * (rows - A.cols());  // per row group
  if (dof < 1.5) return std::numeric_limits<double>::infinity();
  double position_sum = 0.0, velocity_sum = 0.0;
  for (int j = 0; j < intervals; ++j) {
    position_sum += r.segment<3>(6 * j).squaredNorm();
    velocity_sum += r.segment<3>(6 * j + 3).squaredNorm();
  }
  const double position_var = position_sum / dof, velocity_var = velocity_sum / dof;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A.transpose() * A);
  if (ldlt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const Eigen::VectorXd g = A * ldlt.solve(Eigen::VectorXd::Unit(A.cols(), last));
  double var_s = 0.0;
  for (int j = 0; j < intervals; ++j) {
    var_s += velocity_var * g.segment<3>(6 * j + 3).squaredNorm();
    var_s += position_var * g.segment<3>(6 * j).squaredNorm();
    if (j + 1 < intervals) var_s -= position_var * g.segment<3>(6 * j).dot(g.segment<3>(6 * j + 6));
  }
  const double s = x(last);
  return var_s > 0 && s != 0 ? std::sqrt(var_s) / std::abs(s) : std::numeric_limits<double>::infinity();
}

// Least squares with unit-norm column scaling, so the conditioning test does
// not depend on the arbitrary SfM unit.
bool solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, Eigen::VectorXd* x) {
  const Eigen::VectorXd norms = A.colwise().norm().transpose();
  if (!(norms.minCoeff() > 0.0)) return false;
  const Eigen::MatrixXd As = A * norms.cwiseInverse().asDiagonal();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(As, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  if (!(sv(sv.size() - 1) > 1e-8 * sv(0))) return false;
  *x = svd.solve(b).cwiseQuotient(norms);
  return x->allFinite();
}

Eigen::Matrix<double, 3, 2> tangentBasis(const Eigen::Vector3d& g) {
  const Eigen::Vector3d a = g.normalized();
  const Eigen::Vector3d helper =
      std::abs(a.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = a.cross(helper).normalized();
  B.col(1) = a.cross(B.col(0));
  return B;
}

}  // namespace

bool alignVisualInertial(const std::vector<Eigen::Quaterniond>& q_sb,
                         const std::vector<Eigen::Vector3d>& p_sc,
                         const std::vector<std::shared_ptr<ImuPreintegration>>& preintegrations,
                         const Eigen::Vector3d& t_bc, double g_norm,
                         double max_gravity_norm_error, LinearAlignment* result,
                         std::string* reason) {
  const int n = static_cast<int>(q_sb.size());
  if (n < 3 || static_cast<int>(p_sc.size()) != n ||
      static_cast<int>(preintegrations.size()) != n) {
    *reason = "alignment: need >= 3 frames with one pose and preintegration each";
    return false;
  }
  Eigen::MatrixXd A;
  Eigen::VectorXd b, x;
  stack(q_sb, p_sc, preintegrations, t_bc, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(),
        &A, &b);
  if (!solve(A, b, &x)) {
    *reason = "alignment ill-conditioned (not enough motion for velocity, gravity and scale)";
    return false;
  }
  Eigen::Vector3d g = x.segment<3>(3 * n);
  double s = x(3 * n + 3);
  result->free_gravity_norm = g.norm();
  result->free_scale = s;
  if (std::abs(g.norm() - g_norm) > max_gravity_norm_error || !(s > 0.0)) {
    std::ostringstream out;
    out << "alignment implausible: free gravity norm " << g.norm() << " (expected " << g_norm
        << " +- " << max_gravity_norm_error << "), scale " << s;
    *reason = out.str();
    return false;
  }

  // Known norm: g = |g| * dir, updated on the 2-DOF tangent of the direction.
  g = g.normalized() * g_norm;
  for (int iteration = 0; iteration < 4; ++iteration) {
    const Eigen::Matrix<double, 3, 2> B = tangentBasis(g);
    stack(q_sb, p_sc, preintegrations, t_bc, g, B, &A, &b);
    if (!solve(A, b, &x)) {
      *reason = "alignment ill-conditioned during gravity refinement";
      return false;
    }
    g = (g + B * x.segment<2>(3 * n)).normalized() * g_norm;
  }
  s = x(3 * n + 2);
  result->scale_rel_sigma = scaleRelativeSigma(A, b, x);
  if (!(s > 0.0)) {
    *reason = "alignment implausible: refined scale " + std::to_string(s) + " is not positive";
    return false;
  }
  result->v_s.resize(n);
  for (int k = 0; k < n; ++k) result->v_s[k] = x.segment<3>(3 * k);
  result->gravity_s = g;
  result->scale = s;
  return true;
}

}  // namespace e2vins
