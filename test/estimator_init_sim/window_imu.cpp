#include "window_imu.h"

#include <algorithm>

namespace e2vins {
namespace init_sim {
namespace {

// The IMU at time t, linearly interpolated, held at the ends.
ImuSample imuAt(const std::vector<ImuSample>& imu, double t) {
  const auto after =
      std::upper_bound(imu.begin(), imu.end(), t, [](double time, const ImuSample& s) { return time < s.t; });
  ImuSample s = after == imu.end() ? imu.back() : *after;
  if (after != imu.end() && after != imu.begin()) {
    const ImuSample& a = *(after - 1);
    const double u = (t - a.t) / (after->t - a.t);
    s.acc = (1 - u) * a.acc + u * after->acc;
    s.gyr = (1 - u) * a.gyr + u * after->gyr;
  }
  s.t = t;
  return s;
}

}  // namespace

std::vector<std::shared_ptr<ImuPreintegration>> preintegrateWindow(const std::vector<double>& frame_times,
                                                                   const std::vector<ImuSample>& imu,
                                                                   const Config& config) {
  const ImuNoise noise = e2vins::imuNoiseOf(config);
  std::vector<std::shared_ptr<ImuPreintegration>> out(frame_times.size());
  if (imu.empty()) return out;
  for (size_t k = 1; k < frame_times.size(); ++k) {
    const double t0 = frame_times[k - 1] + config.td, t1 = frame_times[k] + config.td;
    out[k] = std::make_shared<ImuPreintegration>(imuAt(imu, t0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                                 noise);
    for (const ImuSample& s : imu)
      if (s.t > t0 && s.t < t1) out[k]->push(s);
    out[k]->push(imuAt(imu, t1));
  }
  return out;
}

}  // namespace init_sim
}  // namespace e2vins
