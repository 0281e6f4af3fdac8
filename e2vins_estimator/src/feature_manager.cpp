#include "e2vins/estimator/feature_manager.h"

#include <cmath>
#include <vector>

#include <Eigen/SVD>

namespace e2vins {

namespace {
constexpr double kMinDepth = 0.1;    // m; closer points are triangulation noise
constexpr double kMaxDepth = 500.0;  // m; farther ones carry no translation info
constexpr double kMinTriangulationBaseline = 0.01;  // m between the anchor camera and the farthest other view
}  // namespace

Eigen::Vector3d FeatureManager::atStamp(const FeatureObservation& o) const {
  Eigen::Vector3d pt(o.x, o.y, 1.0);
  if (readout_ > 0 && std::isfinite(o.vx) && std::isfinite(o.vy)) {
    const double row_delay = rowDelay(o.v);
    pt.x() -= o.vx * row_delay;
    pt.y() -= o.vy * row_delay;
  }
  return pt;
}

bool FeatureManager::addFrame(int slot, const FeatureFrame& frame, double td) {
  int tracked = 0, fresh = 0;
  for (const FeatureObservation& o : frame.features) {
    if (o.camera != 0) continue;  // cam1 observations join below
    if (!std::isfinite(o.x) || !std::isfinite(o.y)) continue;
    TrackObservation ob;
    ob.pt = atStamp(o);
    ob.uv = Eigen::Vector2d(o.u, o.v);
    ob.vel = Eigen::Vector2d(std::isfinite(o.vx) ? o.vx : 0.0, std::isfinite(o.vy) ? o.vy : 0.0);
    ob.td = td;
    ob.row_delay = rowDelay(o.v);
    ob.dynamicity = o.dynamicity;
    auto it = tracks_.find(o.id);
    if (it == tracks_.end() || it->second.endFrame() != slot - 1) {
      // New track (or one with a gap, which restarts: the window must see
      // every observation in consecutive slots).
      FeatureTrack f;
      f.id = o.id;
      f.start_frame = slot;
      f.obs.push_back(ob);
      tracks_[o.id] = f;
      ++fresh;
    } else {
      // A new corner has no velocity yet; its first observation (the
      // track's anchor) takes the second one's, for the rolling-shutter and
      // time-offset corrections alike.
      TrackObservation& first = it->second.obs.front();
      if (it->second.obs.size() == 1 && first.vel.isZero()) {
        first.vel = ob.vel;
        first.pt.head<2>() -= first.vel * first.row_delay;
      }
      it->second.obs.push_back(ob);
      ++tracked;
    }
  }
  for (const FeatureObservation& o : frame.features) {
    if (o.camera != 1 || !std::isfinite(o.x) || !std::isfinite(o.y)) continue;
    auto it = tracks_.find(o.id);
    if (it == tracks_.end() || it->second.endFrame() != slot) continue;  // no cam0 match in this frame
    TrackObservation& ob = it->second.obs.back();
    const Eigen::Vector3d ray = R_c1c0_ * ob.pt;
    const Eigen::Vector3d right = atStamp(o);
    if (min_disparity_ > 0 && !(ray.z() > 0 && (ray.head<2>() / ray.z() - right.head<2>()).norm() >= min_disparity_))
      continue;
    ob.has_right = true;
    ob.pt_right = right;
  }
  last_tracked_ = tracked;
  if (slot < 2 || tracked < 20 || fresh > tracked) return true;

  // Mean parallax between the two frames before this one.
  double sum = 0.0;
  int n = 0;
  for (const auto& kv : tracks_) {
    const FeatureTrack& f = kv.second;
    if (f.start_frame <= slot - 2 && f.endFrame() >= slot - 1) {
      const Eigen::Vector3d& a = f.obs[slot - 2 - f.start_frame].pt;
      const Eigen::Vector3d& b = f.obs[slot - 1 - f.start_frame].pt;
      sum += (a - b).head<2>().norm();
      ++n;
    }
  }
  if (n == 0) return true;
  return sum / n >= min_parallax_;
}

bool FeatureManager::usable(const FeatureTrack& f, int window_size) const {
  return f.obs.size() >= 2 && f.start_frame < window_size - 1;
}

int FeatureManager::usableCount(int window_size) const {
  int n = 0;
  for (const auto& kv : tracks_)
    if (usable(kv.second, window_size)) ++n;
  return n;
}

Eigen::Vector3d FeatureManager::worldPoint(const FeatureTrack& f, const WindowPoses& poses) {
  const int i = f.start_frame;
  const Eigen::Vector3d P_c = f.obs.front().pt / f.inv_depth;
  return poses.q[i] * (poses.R_bc * P_c + poses.t_bc) + poses.p[i];
}

namespace {

// Two DLT rows of the normalized observation x in a camera with pose
// X_cam = R X_anchor + t relative to the anchor camera.
void addDltRows(const Eigen::Vector3d& x, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                std::vector<Eigen::Matrix<double, 1, 4>>* rows) {
  Eigen::Matrix<double, 3, 4> P;
  P.leftCols<3>() = R;
  P.col(3) = t;
  rows->push_back(x.x() * P.row(2) - P.row(0));
  rows->push_back(x.y() * P.row(2) - P.row(1));
}

}  // namespace

void FeatureManager::triangulate(const WindowPoses& poses) {
  std::vector<Eigen::Matrix<double, 1, 4>> rows;
  for (auto& kv : tracks_) {
    FeatureTrack& f = kv.second;
    if (f.inv_depth > 0) continue;
    // DLT in the anchor camera frame: every observation gives two rows of
    // [x P_3 - P_1; y P_3 - P_2] X = 0 with P = [R | t] of its camera.
    const int i = f.start_frame;
    const Eigen::Matrix3d R_wci = poses.q[i].toRotationMatrix() * poses.R_bc;
    const Eigen::Vector3d t_wci = poses.q[i] * poses.t_bc + poses.p[i];
    rows.clear();
    double baseline = 0.0;
    for (size_t k = 0; k < f.obs.size(); ++k) {
      const int j = i + static_cast<int>(k);
      const Eigen::Matrix3d R_wbj = poses.q[j].toRotationMatrix();
      const Eigen::Matrix3d R_wcj = R_wbj * poses.R_bc;
      const Eigen::Vector3d t_wcj = poses.q[j] * poses.t_bc + poses.p[j];
      addDltRows(f.obs[k].pt, R_wcj.transpose() * R_wci, R_wcj.transpose() * (t_wci - t_wcj), &rows);
      baseline = std::max(baseline, (t_wcj - t_wci).norm());
      if (poses.has_cam1 && f.obs[k].has_right) {
        const Eigen::Matrix3d R_wc1 = R_wbj * poses.R_bc1;
        const Eigen::Vector3d t_wc1 = poses.q[j] * poses.t_bc1 + poses.p[j];
        baseline = std::max(baseline, (t_wc1 - t_wci).norm());
        addDltRows(f.obs[k].pt_right, R_wc1.transpose() * R_wci, R_wc1.transpose() * (t_wci - t_wc1), &rows);
      }
    }
    // Without a baseline (a standstill) the depth would be the noise's.
    if (rows.size() < 4 || baseline < kMinTriangulationBaseline) continue;
    Eigen::MatrixXd A(rows.size(), 4);
    for (size_t r = 0; r < rows.size(); ++r) A.row(r) = rows[r];
    const Eigen::Vector4d X = Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeThinV).matrixV().col(3);
    if (std::abs(X(3)) < 1e-12) continue;
    const double depth = X(2) / X(3);
    if (std::isfinite(depth) && depth > kMinDepth && depth < kMaxDepth) f.inv_depth = 1.0 / depth;
  }
}

void FeatureManager::removeBadDepths() {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    const double d = it->second.inv_depth;
    if (it->second.obs.size() >= 2 && d != -1.0 && !(d > 1.0 / kMaxDepth && d < 1.0 / kMinDepth))
      it = tracks_.erase(it);
    else
      ++it;
  }
}

void FeatureManager::removeOldest(const WindowPoses& poses) {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    FeatureTrack& f = it->second;
    if (f.start_frame != 0) {
      --f.start_frame;
      ++it;
      continue;
    }
    if (f.obs.size() < 2) {
      it = tracks_.erase(it);
      continue;
    }
    if (f.inv_depth > 0) {
      // Move the anchor to slot 1: express the point in its camera.
      const Eigen::Vector3d P_w = worldPoint(f, poses);
      const Eigen::Vector3d P_b1 = poses.q[1].conjugate() * (P_w - poses.p[1]);
      const Eigen::Vector3d P_c1 = poses.R_bc.transpose() * (P_b1 - poses.t_bc);
      f.inv_depth = P_c1.z() > kMinDepth ? 1.0 / P_c1.z() : -1.0;
    }
    f.obs.erase(f.obs.begin());
    ++it;
  }
}

void FeatureManager::removeOldestNoDepth() {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    FeatureTrack& f = it->second;
    if (f.start_frame != 0) {
      --f.start_frame;
      ++it;
    } else if (f.obs.size() < 2) {
      it = tracks_.erase(it);
    } else {
      f.obs.erase(f.obs.begin());
      f.inv_depth = -1.0;
      ++it;
    }
  }
}

void FeatureManager::removeSecondNewest(int newest) {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    FeatureTrack& f = it->second;
    if (f.start_frame == newest) {
      f.start_frame = newest - 1;
      ++it;
      continue;
    }
    if (f.endFrame() >= newest - 1) {
      const int k = newest - 1 - f.start_frame;
      f.obs.erase(f.obs.begin() + k);
      if (f.obs.empty()) {
        it = tracks_.erase(it);
        continue;
      }
      // Its anchor was the dropped frame: the depth must be re-triangulated.
      if (k == 0) f.inv_depth = -1.0;
    }
    ++it;
  }
}

}  // namespace e2vins
