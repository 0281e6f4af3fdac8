#include <memory>
#include <random>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "analytic_motion.h"
#include "e2vins/estimator/imu_factor.h"
#include "e2vins/estimator/marginalization.h"
#include "e2vins/estimator/pose_manifold.h"
#include "e2vins/estimator/reprojection_factor.h"
#include "e2vins/estimator/so3.h"
#include "numeric_jacobian.h"

using namespace e2vins;
using e2vins_test::AnalyticMotion;

namespace {

// A small window: 3 states with IMU factors between them, 6 landmarks
// anchored in state 0 seen from states 1 and 2 (Huber loss), all perturbed
// from the truth so residuals and loss corrections are non-trivial.
struct SmallWindow {
  std::vector<std::array<double, 7>> pose;
  std::vector<std::array<double, 9>> speedbias;
  std::array<double, 7> ex;
  std::vector<std::array<double, 1>> inv_depth;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::unique_ptr<ceres::LossFunction> loss{new ceres::HuberLoss(1.0)};
  std::vector<std::shared_ptr<ImuPreintegration>> pre;
  struct Block {
    ceres::CostFunction* cost;
    ceres::LossFunction* loss;
    std::vector<double*> params;
  };
  std::vector<Block> blocks;

  SmallWindow() : pose(3), speedbias(3), inv_depth(6) {
    const AnalyticMotion motion;
    std::mt19937 rng(21);
    std::normal_distribution<double> n(0.0, 1.0);
    auto rv = [&](double s) { return Eigen::Vector3d(n(rng) * s, n(rng) * s, n(rng) * s); };
    const Eigen::Quaterniond q_bc(Eigen::Matrix3d((Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished()));
    writePose(Eigen::Vector3d(0.02, 0.01, -0.01), q_bc, ex.data());
    for (int k = 0; k < 3; ++k) {
      const auto s = motion.at(0.2 * k);
      writePose(s.p + rv(0.05), s.q * so3::exp(rv(0.02)), pose[k].data());
      const Eigen::Vector3d v = s.v + rv(0.05);
      for (int i = 0; i < 3; ++i) {
        speedbias[k][i] = v[i];
        speedbias[k][3 + i] = 0.01 * n(rng);
        speedbias[k][6 + i] = 0.001 * n(rng);
      }
    }
    for (int k = 0; k + 1 < 3; ++k) {
      auto p = std::make_shared<ImuPreintegration>(motion.imu(0.2 * k), Eigen::Vector3d::Zero(),
                                                   Eigen::Vector3d::Zero(), ImuNoise());
      for (int s = 1; s <= 40; ++s) p->push(motion.imu(0.2 * k + 0.005 * s));
      pre.push_back(p);
      costs.emplace_back(new ImuFactor(p, motion.gravity()));
      blocks.push_back({costs.back().get(), nullptr,
                        {pose[k].data(), speedbias[k].data(), pose[k + 1].data(), speedbias[k + 1].data()}});
    }
    for (int f = 0; f < 6; ++f) {
      inv_depth[f][0] = 1.0 / (4.0 + f);
      const Eigen::Vector3d pt_i(0.1 * f - 0.25, 0.05 * (f % 3) - 0.05, 1.0);
      for (int j = 1; j < 3; ++j) {
        // Observation 'wrong' by a few pixels (some beyond the Huber knee).
        const Eigen::Vector3d pt_j(pt_i.x() + 0.02 * j + 0.01 * n(rng), pt_i.y() + 0.01 * n(rng), 1.0);
        costs.emplace_back(new ReprojectionFactor(pt_i, pt_j, 460.0 / 1.5));
        blocks.push_back({costs.back().get(), loss.get(),
                          {pose[0].data(), pose[j].data(), ex.data(), inv_depth[f].data()}});
      }
    }
  }
};

// Full Gauss-Newton Hessian/gradient in tangent space from ceres::Problem::Evaluate
// (which applies the loss and the manifolds), ordered as `order`.
void fullHessian(SmallWindow& w, const std::vector<double*>& order, Eigen::MatrixXd* H,
                 Eigen::VectorXd* g) {
  ceres::Problem::Options opts;
  opts.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  opts.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  opts.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(opts);
  PoseManifold manifold;
  for (auto& b : w.blocks) problem.AddResidualBlock(b.cost, b.loss, b.params);
  for (auto& p : w.pose) problem.SetManifold(p.data(), &manifold);
  problem.SetManifold(w.ex.data(), &manifold);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = order;
  std::vector<double> residuals, gradient;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, nullptr, &residuals, &gradient, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  *H = J.transpose() * J;
  *g = Eigen::Map<Eigen::VectorXd>(gradient.data(), gradient.size());
}

}  // namespace

TEST(Marginalization, PriorHessianEqualsSchurComplementOfReplacedTerms) {
  SmallWindow w;
  // Drop state 0 (pose + speedbias) and the landmarks anchored in it.
  Marginalizer marg;
  for (auto& b : w.blocks) {
    MarginalizationResidual res;
    res.cost = b.cost;
    res.loss = b.loss;
    res.blocks = b.params;
    for (size_t k = 0; k < b.params.size(); ++k) {
      const double* p = b.params[k];
      bool drop = p == w.pose[0].data() || p == w.speedbias[0].data();
      for (auto& d : w.inv_depth) drop |= p == d.data();
      if (drop) res.drop.push_back(static_cast<int>(k));
    }
    marg.addResidual(res);
  }
  std::shared_ptr<MarginalizationPrior> prior;
  std::string error;
  ASSERT_TRUE(marg.marginalize(&prior, &error)) << error;

  // Reference: kept blocks in the prior's order, then dropped ones.
  std::vector<double*> order = prior->blocks;
  order.push_back(w.pose[0].data());
  order.push_back(w.speedbias[0].data());
  for (auto& d : w.inv_depth) order.push_back(d.data());
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  fullHessian(w, order, &H, &g);
  const int m = prior->tangentDim();
  const int n = static_cast<int>(H.rows()) - m;
  ASSERT_EQ(m, 6 + 9 + 6 + 9 + 6);  // pose1 sb1 pose2 sb2 ex
  ASSERT_EQ(n, 6 + 9 + 6);
  const Eigen::MatrixXd Hdd_inv = H.bottomRightCorner(n, n).inverse();
  const Eigen::MatrixXd schur =
      H.topLeftCorner(m, m) - H.topRightCorner(m, n) * Hdd_inv * H.bottomLeftCorner(n, m);
  const Eigen::VectorXd schur_g = g.head(m) - H.topRightCorner(m, n) * Hdd_inv * g.tail(n);
  const double scale = schur.cwiseAbs().maxCoeff();
  EXPECT_LT((prior->H - schur).cwiseAbs().maxCoeff() / scale, 1e-8);
  EXPECT_LT((prior->J.transpose() * prior->J - schur).cwiseAbs().maxCoeff() / scale, 1e-8);
  EXPECT_LT((prior->J.transpose() * prior->r0 - schur_g).norm() / std::max(1.0, schur_g.norm()), 1e-6);
}

TEST(Marginalization, PriorFactorIsR0AtLinearizationPointAndHasExactJacobians) {
  SmallWindow w;
  Marginalizer marg;
  for (auto& b : w.blocks) {
    MarginalizationResidual res{b.cost, b.loss, b.params, {}};
    for (size_t k = 0; k < b.params.size(); ++k)
      if (b.params[k] == w.pose[0].data() || b.params[k] == w.speedbias[0].data() ||
          b.params[k] == w.inv_depth[0].data())
        res.drop.push_back(static_cast<int>(k));
    // Only the IMU factor 0-1 and the first landmark's observations.
    if (b.params[0] == w.pose[0].data() && (b.params.size() == 4 && (b.params[1] == w.speedbias[0].data() || b.params[3] == w.inv_depth[0].data())))
      marg.addResidual(res);
  }
  std::shared_ptr<MarginalizationPrior> prior;
  std::string error;
  ASSERT_TRUE(marg.marginalize(&prior, &error)) << error;
  MarginalizationFactor factor(prior);

  std::vector<std::vector<double>> x;
  std::vector<const ceres::Manifold*> manifolds;
  PoseManifold pose_manifold;
  for (size_t k = 0; k < prior->blocks.size(); ++k) {
    x.push_back(prior->x0[k]);
    manifolds.push_back(prior->sizes[k] == 7 ? &pose_manifold : nullptr);
  }
  {
    std::vector<double*> ptrs;
    for (auto& b : x) ptrs.push_back(b.data());
    Eigen::VectorXd r(factor.num_residuals());
    factor.Evaluate(ptrs.data(), r.data(), nullptr);
    EXPECT_LT((r - prior->r0).norm(), 1e-12);
  }
  // Move away from x0 (rotations by ~0.3 rad) and check the Jacobians.
  std::mt19937 rng(2);
  std::normal_distribution<double> nd(0.0, 0.3);
  for (size_t k = 0; k < x.size(); ++k) {
    std::vector<double> moved(x[k].size());
    std::vector<double> d(manifolds[k] ? 6 : x[k].size());
    for (double& v : d) v = nd(rng);
    if (manifolds[k]) manifolds[k]->Plus(x[k].data(), d.data(), moved.data());
    else for (size_t i = 0; i < d.size(); ++i) moved[i] = x[k][i] + d[i];
    x[k] = moved;
  }
  const auto ana = e2vins_test::analyticTangentJacobians(factor, x, manifolds);
  const auto num = e2vins_test::numericTangentJacobians(factor, x, manifolds);
  EXPECT_LT(e2vins_test::jacobianRelativeError(ana, num), 1e-6);
}

TEST(Marginalization, ReportsWhenNothingIsKept) {
  SmallWindow w;
  Marginalizer marg;
  MarginalizationResidual res{w.blocks[0].cost, nullptr, w.blocks[0].params, {0, 1, 2, 3}};
  marg.addResidual(res);
  std::shared_ptr<MarginalizationPrior> prior;
  std::string error;
  EXPECT_FALSE(marg.marginalize(&prior, &error));
  EXPECT_NE(error.find("no parameter block is kept"), std::string::npos);
}
