#include "e2vins/feature_tracker/feature_tracker.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "e2vins/feature_tracker/affine_refinement.h"
#include "e2vins/feature_tracker/ego_motion_check.h"

namespace e2vins {
namespace {

// A small window drifts less: under forward motion the patch also scales
// and shears, which a larger translation-only window follows worse (on the
// simulator, 11 px halves the drift of 21 px tracks after 2 s and lowers the
// 60 s ATE); the pyramid keeps the capture range.
const cv::Size kKltWindow(11, 11);
constexpr int kKltLevels = 3;
// The backward check starts at the original position, so it only has to
// undo sub-pixel drift: two pyramid levels are plenty and cost less.
constexpr int kBackwardKltLevels = 1;
constexpr double kForwardBackwardTolerance = 0.5;  // px
// The anchor patch is renewed once the view of it has been stretched or
// sheared this much (|entry of A - I|): further, its resampling blurs.
constexpr float kMaxAnchorDeformation = 0.3f;
constexpr int kBorder = 1;                         // px kept clear at the image edge
constexpr double kCornerQuality = 0.01;
// The fundamental-matrix test runs on undistorted points rendered by a
// virtual pinhole so that F_threshold means pixels whatever the lens.
constexpr double kVirtualFocal = 460.0;
constexpr double kRansacConfidence = 0.99;
constexpr int kDynamicityPatchRadius = 1;  // 3x3 mean
// Spacing is enforced with circles drawn at whole pixels around sub-pixel
// positions: distances may come out this much short of min_dist.
constexpr double kMaskRounding = 1.5;
// A track's disagreement with the camera's own motion, averaged over
// published frames with this momentum, drops it above kSelfMotionDrop:
// twice in a row (0.64), or three times in four.
constexpr float kSelfMotionMomentum = 0.6f;
constexpr float kSelfMotionDrop = 0.5f;
// Rays closer than this to 90 degrees off the axis have no usable point on
// the normalized plane (only reachable with fisheye lenses).
constexpr double kMinRayZ = 1e-3;

std::string sizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

bool insideImage(const cv::Point2f& p, int width, int height) {
  return p.x >= kBorder && p.y >= kBorder && p.x < width - kBorder && p.y < height - kBorder;
}

double patchMean(const cv::Mat& map, const cv::Point2f& p) {
  const int cx = cvRound(p.x), cy = cvRound(p.y);
  double sum = 0.0;
  int n = 0;
  for (int y = cy - kDynamicityPatchRadius; y <= cy + kDynamicityPatchRadius; ++y) {
    if (y < 0 || y >= map.rows) continue;
    const float* row = map.ptr<float>(y);
    for (int x = cx - kDynamicityPatchRadius; x <= cx + kDynamicityPatchRadius; ++x) {
      if (x < 0 || x >= map.cols || !std::isfinite(row[x])) continue;
      sum += row[x];
      ++n;
    }
  }
  return n > 0 ? std::clamp(sum / n, 0.0, 1.0) : 0.0;
}

}  // namespace

FeatureTracker::FeatureTracker(const Config& config, int camera_index)
    : camera_(camera_index), gate_(config.freq) {
  if (camera_index < 0 || camera_index >= static_cast<int>(config.cameras.size())) {
    throw std::invalid_argument("feature tracker: camera index " + std::to_string(camera_index) +
                                " but the config has " + std::to_string(config.cameras.size()) +
                                " camera(s)");
  }
  model_ = config.cameras[camera_index].model;
  if (!model_) {
    throw std::invalid_argument("feature tracker: camera " + std::to_string(camera_index) +
                                " has no camera model");
  }
  width_ = config.image_width > 0 ? config.image_width : model_->width();
  height_ = config.image_height > 0 ? config.image_height : model_->height();
  if (width_ <= 2 * kBorder || height_ <= 2 * kBorder) {
    throw std::invalid_argument("feature tracker: image size " + sizeText(width_, height_) +
                                " is too small");
  }
  max_cnt_ = std::max(0, config.max_cnt);
  min_dist_ = std::max(0, config.min_dist);
  f_threshold_ = config.F_threshold;
  flow_back_ = config.flow_back;
  show_track_ = config.show_track;
  dyn_mask_thresh_ = config.dyn_mask_thresh;
}

void FeatureTracker::reset() {
  std::swap(prev_pyramid_, spare_pyramid_);  // keep the buffers
  prev_pyramid_.clear();
  tracks_.clear();
  has_prev_ = false;
  gate_.reset();
  publish_last_ = false;
  track_image_.release();
}

void FeatureTracker::validateInput(double t, const cv::Mat& gray, const cv::Mat* dynamicity) const {
  if (!std::isfinite(t)) throw TrackerInputError("feature tracker: non-finite image time");
  if (has_prev_ && t <= prev_t_) {
    throw TrackerInputError("feature tracker: image time " + std::to_string(t) +
                            " is not after the previous " + std::to_string(prev_t_));
  }
  if (gray.type() != CV_8UC1) {
    throw TrackerInputError("feature tracker: image must be 8-bit single channel (CV_8UC1)");
  }
  if (gray.cols != width_ || gray.rows != height_) {
    throw TrackerInputError("feature tracker: image is " + sizeText(gray.cols, gray.rows) +
                            " but the config says " + sizeText(width_, height_));
  }
  if (dynamicity != nullptr && !dynamicity->empty()) {
    if (dynamicity->type() != CV_32FC1) {
      throw TrackerInputError("feature tracker: dynamicity map must be CV_32FC1");
    }
    if (dynamicity->cols != width_ || dynamicity->rows != height_) {
      throw TrackerInputError("feature tracker: dynamicity map is " +
                              sizeText(dynamicity->cols, dynamicity->rows) + " but the image is " +
                              sizeText(width_, height_));
    }
  }
}

bool FeatureTracker::undistort(const cv::Point2f& pixel, cv::Point2d* normalized) const {
  const Eigen::Vector3d ray = model().lift(Eigen::Vector2d(pixel.x, pixel.y));
  if (!(ray.z() > kMinRayZ) || !ray.allFinite()) return false;
  *normalized = cv::Point2d(ray.x() / ray.z(), ray.y() / ray.z());
  return true;
}

std::vector<FeatureTracker::Track> FeatureTracker::followTracks(const std::vector<cv::Mat>& pyramid) {
  std::vector<Track> survivors;
  if (tracks_.empty() || prev_pyramid_.empty()) return survivors;

  std::vector<cv::Point2f> prev_pts, cur_pts;
  prev_pts.reserve(tracks_.size());
  for (const Track& tr : tracks_) prev_pts.push_back(tr.pixel);

  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  std::vector<uchar> status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(prev_pyramid_, pyramid, prev_pts, cur_pts, status, error, kKltWindow,
                           kKltLevels, criteria);

  std::vector<uchar> back_status;
  std::vector<cv::Point2f> back_pts;
  if (flow_back_) {
    // Start the reverse search at the original position: a consistent track
    // lands back on it, a drifted one does not.
    back_pts = prev_pts;
    cv::calcOpticalFlowPyrLK(pyramid, prev_pyramid_, cur_pts, back_pts, back_status, error,
                             kKltWindow, kBackwardKltLevels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
  }

  survivors.reserve(tracks_.size());
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (!status[i] || !insideImage(cur_pts[i], width_, height_)) {
      ++losses_.no_match;
      continue;
    }
    if (flow_back_) {
      const cv::Point2f d = back_pts[i] - prev_pts[i];
      if (!back_status[i] || d.x * d.x + d.y * d.y > kForwardBackwardTolerance * kForwardBackwardTolerance) {
        ++losses_.failed_flow_back;
        continue;
      }
    }
    Track tr = tracks_[i];
    refineMatch(prev_pyramid_[0], pyramid[0], prev_pts[i], &cur_pts[i], &tr);
    tr.prev_pixel = tr.pixel;
    tr.prev_normalized = tr.normalized;
    tr.pixel = cur_pts[i];
    if (!insideImage(tr.pixel, width_, height_) || !undistort(tr.pixel, &tr.normalized)) {
      ++losses_.no_match;
      continue;
    }
    ++tr.length;
    survivors.push_back(tr);
  }
  return survivors;
}

void FeatureTracker::refineMatch(const cv::Mat& prev, const cv::Mat& next, const cv::Point2f& prev_point,
                                 cv::Point2f* point, Track* track) const {
  const AffineRefinementParams params;
  if (track->anchor) {
    cv::Point2f refined = *point;
    Eigen::Matrix2f warp = track->anchor_warp;
    if (track->anchor->align(next, &refined, &warp, params) &&
        (warp - Eigen::Matrix2f::Identity()).cwiseAbs().maxCoeff() <= kMaxAnchorDeformation) {
      *point = refined;
      track->anchor_warp = warp;
      return;
    }
  }
  // No anchor yet, or it no longer matches (the view changed too much):
  // one step frame to frame, and a new anchor where the track now is.
  // Where even that fails (little texture, patch at the border) the KLT
  // position is kept.
  refineAffine(prev, next, prev_point, point, params);
  auto anchor = std::make_shared<AffineTemplate>();
  if (anchor->build(next, *point, params)) {
    track->anchor = std::move(anchor);
  } else {
    track->anchor.reset();
  }
  track->anchor_warp = Eigen::Matrix2f::Identity();
}

void FeatureTracker::rejectByFundamentalMatrix(std::vector<Track>* tracks) {
  if (f_threshold_ <= 0.0 || tracks->size() < 8) return;
  const double cx = 0.5 * width_, cy = 0.5 * height_;
  std::vector<cv::Point2f> prev_virtual, cur_virtual;
  prev_virtual.reserve(tracks->size());
  cur_virtual.reserve(tracks->size());
  for (const Track& tr : *tracks) {
    const cv::Point2d& a = tr.published_normalized;
    const cv::Point2d& b = tr.normalized;
    prev_virtual.emplace_back(kVirtualFocal * a.x + cx, kVirtualFocal * a.y + cy);
    cur_virtual.emplace_back(kVirtualFocal * b.x + cx, kVirtualFocal * b.y + cy);
  }
  // With (almost) no motion every F explains the data and RANSAC returns an
  // arbitrary one that would cull good tracks: judge only real motion.
  std::vector<float> moved;
  moved.reserve(tracks->size());
  for (size_t i = 0; i < prev_virtual.size(); ++i) {
    moved.push_back(static_cast<float>(cv::norm(cur_virtual[i] - prev_virtual[i])));
  }
  std::nth_element(moved.begin(), moved.begin() + moved.size() / 2, moved.end());
  if (moved[moved.size() / 2] < f_threshold_) return;

  std::vector<uchar> inlier;
  cv::findFundamentalMat(prev_virtual, cur_virtual, cv::FM_RANSAC, f_threshold_,
                         kRansacConfidence, inlier);
  // A degenerate configuration (e.g. no motion at all) yields no model; then
  // there is nothing to judge by and every track is kept.
  if (inlier.size() != tracks->size()) return;
  size_t kept = 0;
  for (size_t i = 0; i < tracks->size(); ++i) {
    if (inlier[i]) (*tracks)[kept++] = (*tracks)[i];
  }
  losses_.off_epipolar += tracks->size() - kept;
  tracks->resize(kept);
}

void FeatureTracker::rejectSelfMoving(const Eigen::Matrix3d& rotation, std::vector<Track>* tracks,
                                      std::vector<cv::Point2f>* moving) {
  std::vector<Eigen::Vector2d> prev, cur;
  prev.reserve(tracks->size());
  cur.reserve(tracks->size());
  for (const Track& tr : *tracks) {
    prev.emplace_back(tr.published_normalized.x, tr.published_normalized.y);
    cur.emplace_back(tr.normalized.x, tr.normalized.y);
  }
  EgoMotionCheckOptions options;
  options.focal = model().focalLength();
  options.seed = next_id_;
  const std::vector<EgoMotionVerdict> verdict = checkEgoMotion(prev, cur, rotation, options);
  size_t kept = 0;
  for (size_t i = 0; i < tracks->size(); ++i) {
    Track& tr = (*tracks)[i];
    if (verdict[i] != EgoMotionVerdict::kUndecided) {
      const float against = verdict[i] == EgoMotionVerdict::kInconsistent ? 1.0f : 0.0f;
      tr.self_motion = kSelfMotionMomentum * tr.self_motion + (1.0f - kSelfMotionMomentum) * against;
    }
    if (tr.self_motion > kSelfMotionDrop) {
      moving->push_back(tr.pixel);
      ++losses_.moving_against_camera;
      continue;
    }
    (*tracks)[kept++] = tr;
  }
  tracks->resize(kept);
}

void FeatureTracker::cullCrowded(std::vector<Track>* tracks) {
  // Longest-lived tracks claim their neighbourhood first; a younger track
  // closer than min_dist to an older one is dropped (ties keep the older id).
  // Exact distances, less the slack of the whole-pixel mask circles new
  // corners are kept out of, so that a fresh corner is not culled next frame.
  std::stable_sort(tracks->begin(), tracks->end(), [](const Track& a, const Track& b) {
    return a.length > b.length;
  });
  const double cull_dist = std::max(0.0, min_dist_ - kMaskRounding);
  std::vector<Track> kept;
  kept.reserve(std::min<size_t>(tracks->size(), max_cnt_));
  for (const Track& tr : *tracks) {
    if (static_cast<int>(kept.size()) >= max_cnt_) break;
    const bool crowded = std::any_of(kept.begin(), kept.end(), [&](const Track& k) {
      const cv::Point2f d = k.pixel - tr.pixel;
      return d.x * d.x + d.y * d.y < cull_dist * cull_dist;
    });
    if (!crowded) kept.push_back(tr);
  }
  losses_.crowded += tracks->size() - kept.size();
  *tracks = std::move(kept);
}

void FeatureTracker::seedNewCorners(const cv::Mat& gray, const cv::Mat* dynamicity,
                                    const std::vector<cv::Point2f>& moving, std::vector<Track>* tracks) {
  const int wanted = max_cnt_ - static_cast<int>(tracks->size());
  if (wanted <= 0) return;
  cv::Mat& allowed = seed_mask_;
  allowed.create(height_, width_, CV_8UC1);
  allowed.setTo(255);
  if (min_dist_ > 0) {
    for (const Track& tr : *tracks) {
      cv::circle(allowed, cv::Point(cvRound(tr.pixel.x), cvRound(tr.pixel.y)), min_dist_,
                 cv::Scalar(0), cv::FILLED);
    }
  }
  if (dynamicity != nullptr && !dynamicity->empty()) {
    allowed.setTo(0, *dynamicity > dyn_mask_thresh_);
  }
  // Around a track dropped as moving, its object (a mover's neighbours move too).
  const int moving_radius = std::max(2 * min_dist_, 10);
  for (const cv::Point2f& p : moving)
    cv::circle(allowed, cv::Point(cvRound(p.x), cvRound(p.y)), moving_radius, cv::Scalar(0), cv::FILLED);
  // min distance 0 would skip the spacing test; 1 px is the same.
  corner_detector_.detect(gray, allowed, wanted, kCornerQuality, std::max(1, min_dist_), &corners_);
  for (const cv::Point2f& c : corners_) {
    cv::Point2d xy;
    if (!insideImage(c, width_, height_) || !undistort(c, &xy)) continue;
    tracks->push_back(Track{next_id_++, 1, c, c, xy, xy, xy, nullptr, Eigen::Matrix2f::Identity(), 0.0f});
  }
}

FeatureFrame FeatureTracker::track(double t, const cv::Mat& gray, const cv::Mat* dynamicity,
                                   const Eigen::Matrix3d* rotation_since_published) {
  validateInput(t, gray, dynamicity);

  // Built into last-but-one frame's buffers: no large allocations per frame.
  cv::buildOpticalFlowPyramid(gray, spare_pyramid_, kKltWindow, kKltLevels);

  std::vector<Track> tracks = followTracks(spare_pyramid_);
  cullCrowded(&tracks);
  // The costly parts only on frames passed on (the others are just tracked
  // through): the epipolar test against the last published frame, which also
  // gives it more parallax, and the corner search.
  const bool publish = gate_.admit(t);
  if (publish) {
    rejectByFundamentalMatrix(&tracks);
    std::vector<cv::Point2f> moving;
    if (rotation_since_published) rejectSelfMoving(*rotation_since_published, &tracks, &moving);
    seedNewCorners(gray, dynamicity, moving, &tracks);
    for (Track& tr : tracks) tr.published_normalized = tr.normalized;
  }

  const double dt = has_prev_ ? t - prev_t_ : 0.0;
  FeatureFrame frame;
  frame.t = t;
  frame.features.reserve(tracks.size());
  for (const Track& tr : tracks) {
    const cv::Point2d& xy = tr.normalized;
    FeatureObservation obs;
    obs.id = tr.id;
    obs.camera = camera_;
    obs.u = tr.pixel.x;
    obs.v = tr.pixel.y;
    obs.x = xy.x;
    obs.y = xy.y;
    if (tr.length > 1 && dt > 0.0) {
      obs.vx = (xy.x - tr.prev_normalized.x) / dt;
      obs.vy = (xy.y - tr.prev_normalized.y) / dt;
    }
    if (dynamicity != nullptr && !dynamicity->empty()) obs.dynamicity = patchMean(*dynamicity, tr.pixel);
    frame.features.push_back(obs);
  }

  tracks_ = std::move(tracks);
  std::swap(prev_pyramid_, spare_pyramid_);
  prev_t_ = t;
  has_prev_ = true;
  publish_last_ = publish;
  if (show_track_) drawTracks(gray);
  return frame;
}

void FeatureTracker::drawTracks(const cv::Mat& gray) {
  cv::cvtColor(gray, track_image_, cv::COLOR_GRAY2BGR);
  constexpr double kMatureLength = 20.0;  // frames after which a track counts as long-lived
  for (const Track& tr : tracks_) {
    const double age = std::min(1.0, (tr.length - 1) / kMatureLength);
    const cv::Scalar colour(0, 255 * age, 255 * (1.0 - age));  // BGR: red -> green
    if (tr.length > 1) cv::line(track_image_, tr.prev_pixel, tr.pixel, colour, 1, cv::LINE_AA);
    cv::circle(track_image_, tr.pixel, 2, colour, cv::FILLED, cv::LINE_AA);
  }
}

}  // namespace e2vins
