// Linear multi-view triangulation for the window SfM.
#include <Eigen/SVD>

#include "e2vins/estimator/sfm.h"

namespace e2vins {

Eigen::Vector3d triangulateDlt(const std::vector<Eigen::Matrix3d>& R_cw,
                               const std::vector<Eigen::Vector3d>& t_cw,
                               const std::vector<Eigen::Vector2d>& observations) {
  // Each view contributes x * P.row(2) - P.row(0) = 0 and y * P.row(2) - P.row(1) = 0.
  Eigen::MatrixXd A(2 * observations.size(), 4);
  for (size_t i = 0; i < observations.size(); ++i) {
    Eigen::Matrix<double, 3, 4> P;
    P << R_cw[i], t_cw[i];
    A.row(2 * i) = observations[i].x() * P.row(2) - P.row(0);
    A.row(2 * i + 1) = observations[i].y() * P.row(2) - P.row(1);
  }
  const Eigen::Vector4d X = Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeFullV).matrixV().col(3);
  return X.head<3>() / X(3);
}

}  // namespace e2vins
