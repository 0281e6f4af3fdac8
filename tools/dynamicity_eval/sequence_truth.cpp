#include "sequence_truth.h"

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "e2vins/common/tum_trajectory.h"

namespace e2vins {

PoseTruth::PoseTruth(const std::string& tum_path) : poses_(readTumTrajectory(tum_path)) {
  if (poses_.size() < 2) throw std::runtime_error(tum_path + ": fewer than 2 poses");
}

TimedPose PoseTruth::at(double t) const {
  t = std::clamp(t, poses_.front().t, poses_.back().t);
  auto it = std::upper_bound(poses_.begin(), poses_.end(), t,
                             [](double value, const TimedPose& p) { return value < p.t; });
  if (it == poses_.end()) return poses_.back();
  if (it == poses_.begin()) return poses_.front();
  const TimedPose& b = *it;
  const TimedPose& a = *(it - 1);
  const double s = (t - a.t) / (b.t - a.t);
  TimedPose out;
  out.t = t;
  out.p = (1.0 - s) * a.p + s * b.p;
  out.q = a.q.slerp(s, b.q);
  return out;
}

Eigen::Vector3d PoseTruth::bodyVelocity(double t, double h) const {
  const TimedPose a = at(t - h), b = at(t + h), c = at(t);
  const double dt = b.t - a.t;
  if (dt <= 0.0) return Eigen::Vector3d::Zero();
  return c.q.conjugate() * ((b.p - a.p) / dt);
}

StreetPlanes readStreetPlanes(const std::string& meta_json_path) {
  StreetPlanes planes;
  std::ifstream in(meta_json_path);
  if (!in) return planes;
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::smatch m;
  static const std::regex facade("\"facade_y\"\\s*:\\s*\\[\\s*([-0-9.eE+]+)\\s*,\\s*([-0-9.eE+]+)");
  if (std::regex_search(text, m, facade)) {
    planes.facade_y[0] = std::stod(m[1]);
    planes.facade_y[1] = std::stod(m[2]);
  }
  return planes;
}

std::vector<FeatureDepth> planeDepthSamples(const CameraModel& camera, const Eigen::Matrix4d& body_T_cam,
                                            const TimedPose& body, const StreetPlanes& planes, int step) {
  const Eigen::Matrix3d R_wc = body.q.toRotationMatrix() * body_T_cam.topLeftCorner<3, 3>();
  const Eigen::Vector3d p_wc = body.p + body.q * body_T_cam.topRightCorner<3, 1>();
  std::vector<FeatureDepth> samples;
  for (int v = step / 2; v < camera.height(); v += step) {
    for (int u = step / 2; u < camera.width(); u += step) {
      const Eigen::Vector3d f = camera.lift(Eigen::Vector2d(u, v));
      if (!f.allFinite() || f.z() <= 1e-6) continue;
      const Eigen::Vector3d d = R_wc * f;
      double s = planes.max_depth / f.z();
      if (d.z() < -1e-9) s = std::min(s, -p_wc.z() / d.z());
      for (double y : planes.facade_y) {
        const double sy = (y - p_wc.y()) / d.y();
        if (std::abs(d.y()) > 1e-9 && sy > 0) s = std::min(s, sy);
      }
      FeatureDepth sample;
      sample.u = u;
      sample.v = v;
      sample.depth = std::max(0.3, s * f.z());
      samples.push_back(sample);
    }
  }
  return samples;
}

}  // namespace e2vins
