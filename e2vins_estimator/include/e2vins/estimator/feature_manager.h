// The window's feature tracks: observations per window frame, anchor frame,
// inverse depth, keyframe decision by parallax, triangulation (DLT).
// Frame indices are window slots 0..window_size; sliding the window shifts
// them.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/common/types.h"

namespace e2vins {

struct TrackObservation {
  Eigen::Vector3d pt{0, 0, 1};   // normalized, z = 1
  Eigen::Vector2d uv{0, 0};      // pixel
  Eigen::Vector2d vel{0, 0};     // normalized-plane velocity
  double td = 0.0;               // time offset the frame was stamped with
  double row_delay = 0.0;        // rolling shutter: s from the stamp to this row's readout
  double dynamicity = 0.0;
  // Stereo: the same feature in cam1 of this frame, when the matcher found it.
  bool has_right = false;
  Eigen::Vector3d pt_right{0, 0, 1};  // cam1 normalized, z = 1
};

struct FeatureTrack {
  int64_t id = 0;
  int start_frame = 0;                    // anchor: first window slot observing it
  std::vector<TrackObservation> obs;      // obs[k] is in slot start_frame + k
  double inv_depth = -1.0;                // <= 0: not triangulated
  int endFrame() const { return start_frame + static_cast<int>(obs.size()) - 1; }
};

// Body poses of the window slots (world frame) and the camera extrinsic,
// as needed for triangulation and depth transfer.
struct WindowPoses {
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Quaterniond> q;
  Eigen::Matrix3d R_bc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_bc = Eigen::Vector3d::Zero();
  // cam1 extrinsic; used for stereo observations only.
  bool has_cam1 = false;
  Eigen::Matrix3d R_bc1 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_bc1 = Eigen::Vector3d::Zero();
};

class FeatureManager {
 public:
  // min_parallax in normalized units (keyframe_parallax / focal length).
  explicit FeatureManager(double min_parallax) : min_parallax_(min_parallax) {}

  // Stereo: keep a cam1 observation only when its disparity (normalized
  // units, after rotating the cam0 ray into cam1) is at least min_disparity.
  // Far points' disparities of a pixel or two carry more matching error than
  // depth; on our simulator they made the trajectory ~1 % too long.
  void setStereoGate(const Eigen::Matrix3d& R_c1c0, double min_disparity) {
    R_c1c0_ = R_c1c0;
    min_disparity_ = min_disparity;
  }

  // Rolling shutter: row v of an image of `height` rows is read out at
  // stamp + (v - height/2) / height * readout (the middle row at the stamp,
  // as VINS-Mono's rolling_shutter_tr). Observations are moved back along
  // their image velocity to the stamp. readout 0: global shutter.
  void setRollingShutter(double readout, int height) {
    readout_ = readout;
    height_ = height;
  }

  // Adds the cam0 observations of frame `slot`, and the cam1 ones (same id)
  // to the cam0 observation they match. Returns true when the
  // previous frame should stay as a keyframe (i.e. marginalize the oldest),
  // false when the second newest can be dropped.
  bool addFrame(int slot, const FeatureFrame& frame, double td);
  // The normalized point of an observation moved to its frame's stamp.
  Eigen::Vector3d atStamp(const FeatureObservation& o) const;
  double rowDelay(double v) const { return readout_ > 0 ? (v - 0.5 * height_) / height_ * readout_ : 0.0; }

  // Tracks usable in the optimization: >= 2 observations, anchored early
  // enough to have parallax.
  bool usable(const FeatureTrack& f, int window_size) const;
  int usableCount(int window_size) const;

  // Triangulates every track with no depth yet from its >= 2 observations,
  // or from one plus its stereo observations.
  void triangulate(const WindowPoses& poses);
  // Drops tracks whose depth is invalid after a solve.
  void removeBadDepths();

  // Slide when the oldest frame is marginalized: re-anchor tracks that start
  // there to slot 1 (transferring their depth), delete those seen only there.
  void removeOldest(const WindowPoses& poses_before_shift);
  // Without depth transfer (before initialization).
  void removeOldestNoDepth();
  // Slide when the second newest (slot `newest - 1`) is dropped.
  void removeSecondNewest(int newest);

  const std::map<int64_t, FeatureTrack>& tracks() const { return tracks_; }
  std::map<int64_t, FeatureTrack>& tracks() { return tracks_; }
  void clear() { tracks_.clear(); }

  // Landmark in the world frame (needs inv_depth > 0).
  static Eigen::Vector3d worldPoint(const FeatureTrack& f, const WindowPoses& poses);
  // Observations of slot a and b for features seen in both (for init).
  int lastTrackedCount() const { return last_tracked_; }

 private:
  double readout_ = 0.0;
  int height_ = 1;
  double min_parallax_;
  Eigen::Matrix3d R_c1c0_ = Eigen::Matrix3d::Identity();
  double min_disparity_ = 0.0;
  std::map<int64_t, FeatureTrack> tracks_;
  int last_tracked_ = 0;
};

}  // namespace e2vins
