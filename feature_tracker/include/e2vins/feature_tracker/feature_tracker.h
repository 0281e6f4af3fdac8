// KLT feature tracker for one camera.
// ROS-free: takes a grayscale cv::Mat, returns an e2vins::FeatureFrame.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "e2vins/common/config.h"
#include "e2vins/common/types.h"
#include "e2vins/feature_tracker/affine_refinement.h"
#include "e2vins/feature_tracker/corner_detector.h"
#include "e2vins/feature_tracker/publish_gate.h"
#include "e2vins/feature_tracker/tracker_input_error.h"

namespace e2vins {

// Tracks ended, by cause.
struct TrackLosses {
  uint64_t no_match = 0;          // KLT found no match inside the image
  uint64_t failed_flow_back = 0;  // the backward match missed the start
  uint64_t crowded = 0;           // too close to an older track, or beyond max_cnt
  uint64_t off_epipolar = 0;      // outside the fundamental matrix's consensus
  uint64_t moving_against_camera = 0;  // the motion check before initialization
};

class FeatureTracker {
 public:
  // Reads max_cnt, min_dist, F_threshold, flow_back, freq, show_track,
  // dyn_mask_thresh, image size and config.cameras[camera_index].model.
  // Throws std::invalid_argument when the camera index or model is missing.
  FeatureTracker(const Config& config, int camera_index);

  // Tracks the previous features into `gray` (CV_8UC1, configured size) and
  // drops lost and crowded ones. On frames due for publishing (see
  // publishThisFrame) it also applies the F-matrix test and tops up with
  // new corners, so new ids only ever appear in published frames.
  // `dynamicity` (CV_32F, same size, values in [0, 1]) may be null; when
  // given, no corner is seeded where D > dyn_mask_thresh and each feature
  // carries D at its pixel (3x3 mean).
  // `rotation_since_published` (may be null): the camera rotation from the
  // last published frame to this one (maps vectors of that camera frame into
  // this one), from the gyroscope. When given on a published frame, tracks
  // that disagree with the camera's own motion on two published frames
  // (ego_motion_check.h) are dropped and no corner is seeded near them: the
  // tracker does not feed on movers.
  // Throws TrackerInputError on bad input; the tracker state is unchanged.
  FeatureFrame track(double t, const cv::Mat& gray, const cv::Mat* dynamicity = nullptr,
                     const Eigen::Matrix3d* rotation_since_published = nullptr);

  // Why tracks have ended so far (reset() forgets tracks without counting
  // them): where initialization waits, these say whether occlusion, the
  // image border, the epipolar test or the motion check shortens the tracks.
  const TrackLosses& trackLosses() const { return losses_; }

  // Whether the frame of the last track() call is due for publishing
  // (about `freq` Hz; every frame when freq is 0).
  bool publishThisFrame() const { return publish_last_; }

  // BGR image of the last frame with its tracks, coloured by track length
  // (red: new, green: long-lived). Empty unless show_track is set.
  const cv::Mat& trackImage() const { return track_image_; }

  // Forgets all tracks (e.g. after a gap in the stream). Ids keep counting.
  void reset();

  int cameraIndex() const { return camera_; }
  int imageWidth() const { return width_; }
  int imageHeight() const { return height_; }

 private:
  struct Track {
    int64_t id;
    int length;               // frames this feature has been tracked in
    cv::Point2f pixel;
    cv::Point2f prev_pixel;   // where it was in the previous frame
    cv::Point2d normalized;       // undistorted (z = 1) of pixel
    cv::Point2d prev_normalized;  // undistorted of prev_pixel
    cv::Point2d published_normalized;  // undistorted at the last published frame
    // The patch the track is matched against, and the warp from it to the
    // current image (see affine_refinement.h); empty until the first match.
    std::shared_ptr<const AffineTemplate> anchor;
    Eigen::Matrix2f anchor_warp = Eigen::Matrix2f::Identity();
    // Running share of published frames on which the track disagreed with
    // the camera's own motion.
    float self_motion = 0.0f;
  };
  // Refines a KLT match: against the track's anchor patch, else frame to
  // frame (then the anchor is renewed at the new position).
  void refineMatch(const cv::Mat& prev, const cv::Mat& next, const cv::Point2f& prev_point, cv::Point2f* point,
                   Track* track) const;

  void validateInput(double t, const cv::Mat& gray, const cv::Mat* dynamicity) const;
  std::vector<Track> followTracks(const std::vector<cv::Mat>& pyramid);
  void rejectByFundamentalMatrix(std::vector<Track>* tracks);
  // Drops the tracks that keep moving against the camera's rotation-known
  // motion; their pixels go to *moving for the corner search to avoid.
  void rejectSelfMoving(const Eigen::Matrix3d& rotation, std::vector<Track>* tracks,
                        std::vector<cv::Point2f>* moving);
  void cullCrowded(std::vector<Track>* tracks);
  void seedNewCorners(const cv::Mat& gray, const cv::Mat* dynamicity, const std::vector<cv::Point2f>& moving,
                      std::vector<Track>* tracks);
  // Undistorted normalized coordinates; false for a ray the normalized plane
  // cannot hold (fisheye pixel at or beyond 90 degrees off the axis).
  bool undistort(const cv::Point2f& pixel, cv::Point2d* normalized) const;
  void drawTracks(const cv::Mat& gray);

  const CameraModel& model() const { return *model_; }

  // settings (copied from the config once)
  int camera_;
  int width_, height_;
  int max_cnt_, min_dist_;
  double f_threshold_;
  bool flow_back_, show_track_;
  double dyn_mask_thresh_;
  std::shared_ptr<const CameraModel> model_;

  // state
  std::vector<cv::Mat> prev_pyramid_;
  std::vector<cv::Mat> spare_pyramid_;  // buffers reused for the next frame's pyramid
  cv::Mat seed_mask_;                   // reused: where new corners may go
  CornerDetector corner_detector_;
  std::vector<cv::Point2f> corners_;    // reused: the new corners of a frame
  std::vector<Track> tracks_;
  TrackLosses losses_;
  double prev_t_ = 0.0;
  bool has_prev_ = false;
  int64_t next_id_ = 0;
  PublishGate gate_;
  bool publish_last_ = false;
  cv::Mat track_image_;
};

}  // namespace e2vins
