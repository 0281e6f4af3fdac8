#include "e2vins/feature_tracker/stereo_matcher.h"

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace e2vins {
namespace {

// Stereo has no affine refinement and larger shifts than frame to frame:
// a wider window, and pyramid levels enough for ~80 px of disparity.
const cv::Size kStereoKltWindow(21, 21);
constexpr int kStereoKltLevels = 3;
// The backward search starts at the left pixel itself, so it only undoes
// sub-pixel drift (as in the tracker).
constexpr int kBackwardKltLevels = 1;
constexpr double kRoundTripTolerance = 1.0;    // px
// Zero-mean normalized correlation of the two KLT windows: KLT and its round
// trip can settle on a look-alike patch of something else (an occluder);
// the correlation is blind to the gain and offset two cameras differ by.
constexpr double kMinPatchCorrelation = 0.7;
constexpr double kEpipolarTolerancePx = 2.0;   // px on cam1, as an angle via its focal length
constexpr int kBorder = 1;                     // px kept clear at the image edge, as in the tracker
constexpr double kMinRayZ = 1e-3;              // rays nearer 90 deg off the axis have no normalized point
// Shorter baselines (m) are taken as "not calibrated": no geometry to check.
constexpr double kMinBaseline = 1e-3;
// Rays this close to parallel (sin^2 of their angle) meet at infinity:
// zero disparity, neither in front nor behind.
constexpr double kParallelSin2 = 1e-12;

std::string sizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

bool insideImage(const cv::Point2f& p, int width, int height) {
  return p.x >= kBorder && p.y >= kBorder && p.x < width - kBorder && p.y < height - kBorder;
}

// ZNCC of the windows around a (in left) and b (in right), sub-pixel
// sampled; 0 when either is flat (nothing to compare).
double patchCorrelation(const cv::Mat& left, const cv::Mat& right, const cv::Point2f& a, const cv::Point2f& b) {
  cv::Mat pa, pb;
  cv::getRectSubPix(left, kStereoKltWindow, a, pa, CV_32F);
  cv::getRectSubPix(right, kStereoKltWindow, b, pb, CV_32F);
  cv::Scalar mean_a, std_a, mean_b, std_b;
  cv::meanStdDev(pa, mean_a, std_a);
  cv::meanStdDev(pb, mean_b, std_b);
  if (std_a[0] < 1e-3 || std_b[0] < 1e-3) return 0.0;
  pa -= mean_a[0];
  pb -= mean_b[0];
  return pa.dot(pb) / (static_cast<double>(pa.total()) * std_a[0] * std_b[0]);
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

const CameraConfig& cameraOf(const Config& config, int index) {
  if (!config.stereo() || static_cast<int>(config.cameras.size()) < 2) {
    throw std::invalid_argument("stereo matcher: the config is not stereo (num_of_cam " +
                                std::to_string(config.num_of_cam) + ", " +
                                std::to_string(config.cameras.size()) + " camera(s))");
  }
  const CameraConfig& camera = config.cameras[index];
  if (!camera.model) {
    throw std::invalid_argument("stereo matcher: camera " + std::to_string(index) + " has no camera model");
  }
  return camera;
}

}  // namespace

StereoMatcher::StereoMatcher(const Config& config)
    : left_model_(cameraOf(config, 0).model), right_model_(cameraOf(config, 1).model) {
  width_ = config.image_width > 0 ? config.image_width : left_model_->width();
  height_ = config.image_height > 0 ? config.image_height : left_model_->height();
  flow_back_ = config.flow_back;
  const Eigen::Matrix4d cam1_T_cam0 = config.cameras[1].body_T_cam.inverse() * config.cameras[0].body_T_cam;
  r_10_ = cam1_T_cam0.topLeftCorner<3, 3>();
  t_10_ = cam1_T_cam0.topRightCorner<3, 1>();
  essential_ = skew(t_10_) * r_10_;
  has_baseline_ = t_10_.norm() >= kMinBaseline;
  epipolar_tolerance_ = kEpipolarTolerancePx / right_model_->focalLength();
}

void StereoMatcher::validateInput(const cv::Mat& left_gray, const cv::Mat& right_gray) const {
  if (left_gray.type() != CV_8UC1 || right_gray.type() != CV_8UC1) {
    throw TrackerInputError("stereo matcher: both images must be 8-bit single channel (CV_8UC1)");
  }
  if (left_gray.size() != right_gray.size()) {
    throw TrackerInputError("stereo matcher: left image is " + sizeText(left_gray.cols, left_gray.rows) +
                            " but right image is " + sizeText(right_gray.cols, right_gray.rows));
  }
  if (left_gray.cols != width_ || left_gray.rows != height_) {
    throw TrackerInputError("stereo matcher: images are " + sizeText(left_gray.cols, left_gray.rows) +
                            " but the config says " + sizeText(width_, height_));
  }
}

bool StereoMatcher::geometryIsConsistent(const Eigen::Vector3d& left_ray, const Eigen::Vector3d& right_ray,
                                         StereoMatchStats* stats) const {
  if (!has_baseline_) return true;
  // Normal of the epipolar plane in cam1; the right ray must lie in it,
  // judged as an angle so the tolerance means pixels on any lens.
  const Eigen::Vector3d normal = essential_ * left_ray;
  const double normal_norm = normal.norm();
  // A ray along the baseline has no epipolar plane (the point projects
  // onto the epipole): nothing to judge by.
  if (normal_norm > 1e-9 * left_ray.norm() * t_10_.norm()) {
    const double sin_off_plane = std::abs(normal.dot(right_ray)) / (normal_norm * right_ray.norm());
    if (sin_off_plane > epipolar_tolerance_) {
      ++stats->off_epipolar;
      return false;
    }
  }
  // Depths along both rays: least squares of depth0 R r0 + t = depth1 r1.
  const Eigen::Vector3d a = r_10_ * left_ray, b = right_ray;
  const double aa = a.dot(a), bb = b.dot(b), ab = a.dot(b), at = a.dot(t_10_), bt = b.dot(t_10_);
  const double det = aa * bb - ab * ab;
  if (det <= kParallelSin2 * aa * bb) return true;  // at infinity
  const double depth0 = (-at * bb + ab * bt) / det;
  const double depth1 = (aa * bt - ab * at) / det;
  if (!(depth0 > 0.0) || !(depth1 > 0.0)) {
    ++stats->behind_camera;
    return false;
  }
  return true;
}

std::vector<FeatureObservation> StereoMatcher::match(const cv::Mat& left_gray, const cv::Mat& right_gray,
                                                     const FeatureFrame& left, StereoMatchStats* stats) const {
  validateInput(left_gray, right_gray);
  StereoMatchStats local_stats;
  StereoMatchStats* counts = stats != nullptr ? stats : &local_stats;
  *counts = StereoMatchStats{};

  std::vector<const FeatureObservation*> candidates;
  std::vector<cv::Point2f> left_pts, right_pts;
  for (const FeatureObservation& f : left.features) {
    if (f.camera != 0) continue;
    candidates.push_back(&f);
    left_pts.emplace_back(static_cast<float>(f.u), static_cast<float>(f.v));
  }
  counts->candidates = candidates.size();
  std::vector<FeatureObservation> matches;
  if (candidates.empty()) return matches;

  std::vector<cv::Mat> left_pyramid, right_pyramid;
  cv::buildOpticalFlowPyramid(left_gray, left_pyramid, kStereoKltWindow, kStereoKltLevels);
  cv::buildOpticalFlowPyramid(right_gray, right_pyramid, kStereoKltWindow, kStereoKltLevels);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  std::vector<uchar> status, back_status;
  std::vector<float> error;
  right_pts = left_pts;  // initial guess: the left pixel
  cv::calcOpticalFlowPyrLK(left_pyramid, right_pyramid, left_pts, right_pts, status, error, kStereoKltWindow,
                           kStereoKltLevels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<cv::Point2f> back_pts;
  if (flow_back_) {
    back_pts = left_pts;
    cv::calcOpticalFlowPyrLK(right_pyramid, left_pyramid, right_pts, back_pts, back_status, error,
                             kStereoKltWindow, kBackwardKltLevels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
  }

  matches.reserve(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (!status[i]) {
      ++counts->lost;
      continue;
    }
    if (!insideImage(right_pts[i], width_, height_)) {
      ++counts->outside;
      continue;
    }
    if (flow_back_) {
      const cv::Point2f d = back_pts[i] - left_pts[i];
      if (!back_status[i] || d.x * d.x + d.y * d.y > kRoundTripTolerance * kRoundTripTolerance) {
        ++counts->not_round_trip;
        continue;
      }
    }
    if (patchCorrelation(left_gray, right_gray, left_pts[i], right_pts[i]) < kMinPatchCorrelation) {
      ++counts->dissimilar;
      continue;
    }
    const FeatureObservation& l = *candidates[i];
    const Eigen::Vector3d right_ray = right_model_->lift(Eigen::Vector2d(right_pts[i].x, right_pts[i].y));
    if (!(right_ray.z() > kMinRayZ) || !right_ray.allFinite()) {
      ++counts->outside;
      continue;
    }
    if (!geometryIsConsistent(Eigen::Vector3d(l.x, l.y, 1.0), right_ray, counts)) continue;
    FeatureObservation r;
    r.id = l.id;
    r.camera = 1;
    r.u = right_pts[i].x;
    r.v = right_pts[i].y;
    r.x = right_ray.x() / right_ray.z();
    r.y = right_ray.y() / right_ray.z();
    r.dynamicity = l.dynamicity;
    matches.push_back(r);
  }
  counts->matched = matches.size();
  return matches;
}

}  // namespace e2vins
