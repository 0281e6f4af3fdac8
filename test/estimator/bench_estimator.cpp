// Benchmark of the estimator core on the synthetic sequence with 150
// features per frame (752x480 VIODE-like camera, 10 Hz frames, 200 Hz IMU):
// per-frame solve time (median, p90, max), whole-frame time, real-time
// factor of the back end alone, and micro-benchmarks of preintegration and
// factor evaluation. Prints figures; asserts nothing.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "e2vins/estimator/estimator.h"
#include "e2vins/estimator/imu_factor.h"
#include "e2vins/estimator/pose_manifold.h"
#include "e2vins/estimator/reprojection_factor.h"
#include "synthetic_sequence.h"

using Clock = std::chrono::steady_clock;

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

int main(int argc, char** argv) {
  const double duration = argc > 1 ? std::atof(argv[1]) : 30.0;
  e2vins_test::SequenceSpec spec;
  spec.max_features = 150;
  e2vins_test::SyntheticSequence seq(spec);
  seq.config().max_solver_time = 0.04;  // the shipped default (ignored when deterministic)
  e2vins::EstimatorOptions options;
  options.deterministic = true;
  e2vins::Estimator est(seq.config(), options);

  std::vector<double> solve_ms, frame_ms, marg_ms, features;
  std::vector<Eigen::Vector3d> est_p, gt_p;
  double busy_ms = 0.0;
  int resets = 0;
  for (int k = 0; k * seq.imuDt() <= duration; ++k) {
    const e2vins::ImuSample m = seq.imu(k);
    auto t0 = Clock::now();
    est.addImu(m);
    busy_ms += ms(t0, Clock::now());
    if (!seq.isFrame(k)) continue;
    const double t = k * seq.imuDt();
    const e2vins::FeatureFrame frame = seq.frame(t);
    t0 = Clock::now();
    const e2vins::EstimatorResult r = est.processFrame(frame);
    const double f_ms = ms(t0, Clock::now());
    busy_ms += f_ms;
    if (!r.reset_reason.empty()) ++resets;
    if (r.pose_valid) {
      solve_ms.push_back(r.solve_ms);
      frame_ms.push_back(f_ms);
      marg_ms.push_back(r.marginalization_ms);
      features.push_back(r.features);
      est_p.push_back(r.pose.p);
      gt_p.push_back(seq.motion().at(t).p);
    }
  }
  double length = 0;
  for (size_t k = 1; k < gt_p.size(); ++k) length += (gt_p[k] - gt_p[k - 1]).norm();
  const double rmse = est_p.empty() ? 0.0 : e2vins_test::alignedRmse(est_p, gt_p);
  std::printf("bench_estimator: %.0f s synthetic, 150 features/frame, 10 Hz, single-threaded Ceres\n", duration);
  std::printf("  frames solved %zu, resets %d, features in BA median %.0f\n", solve_ms.size(), resets,
              percentile(features, 0.5));
  std::printf("  solve ms: median %.2f  p90 %.2f  max %.2f\n", percentile(solve_ms, 0.5),
              percentile(solve_ms, 0.9), percentile(solve_ms, 1.0));
  std::printf("  frame ms (solve + marginalization + bookkeeping): median %.2f  p90 %.2f\n",
              percentile(frame_ms, 0.5), percentile(frame_ms, 0.9));
  std::printf("  slide + marginalization ms: median %.2f  p90 %.2f\n", percentile(marg_ms, 0.5),
              percentile(marg_ms, 0.9));
  std::printf("  back-end real-time factor %.1fx\n", duration * 1000.0 / std::max(busy_ms, 1e-9));
  std::printf("  ATE RMSE %.4f m over %.1f m (%.3f %%)\n", rmse, length, length > 0 ? 100 * rmse / length : 0.0);

  // Micro-benchmarks.
  const e2vins_test::AnalyticMotion motion;
  auto t0 = Clock::now();
  const int n_pre = 200000;
  e2vins::ImuPreintegration pre(motion.imu(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                e2vins::ImuNoise());
  for (int k = 1; k <= n_pre; ++k) pre.push(motion.imu(k * 0.005));
  std::printf("  preintegration: %.0f samples/s (incl. sample synthesis)\n", n_pre / (ms(t0, Clock::now()) / 1000.0));

  e2vins::ReprojectionFactor rf(Eigen::Vector3d(0.1, 0.05, 1), Eigen::Vector3d(0.12, 0.04, 1), 250.0);
  double pi[7] = {0, 0, 0, 0, 0, 0, 1}, pj[7] = {0.3, 0, 0, 0, 0, 0, 1}, ex[7] = {0, 0, 0, 0, 0, 0, 1},
         lambda[1] = {0.2};
  const double* params[] = {pi, pj, ex, lambda};
  double r[2], j0[14], j1[14], j2[14], j3[2];
  double* jac[] = {j0, j1, j2, j3};
  const int n_eval = 1000000;
  t0 = Clock::now();
  double sink = 0;
  for (int k = 0; k < n_eval; ++k) {
    lambda[0] = 0.2 + 1e-9 * k;
    rf.Evaluate(params, r, jac);
    sink += r[0];
  }
  std::printf("  reprojection factor with Jacobians: %.2f M evals/s (%g)\n",
              n_eval / (ms(t0, Clock::now()) / 1000.0) / 1e6, sink > 0 ? 0.0 : 1.0);
  return 0;
}
