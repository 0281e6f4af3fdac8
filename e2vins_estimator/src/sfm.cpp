// Window SfM: relative pose of the best pair by the five-point method, then
// frames placed outward by PnP while new landmarks are triangulated, then a
// global bundle adjustment.
#include "e2vins/estimator/sfm.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <Eigen/SVD>

#include "e2vins/estimator/sfm_bundle_adjustment.h"

namespace e2vins {
namespace {

using FrameFeatures = std::map<int64_t, Eigen::Vector2d>;

Eigen::Matrix3d rotationOf(const SfmPose& pose) {
  return Eigen::Map<const Eigen::Quaterniond>(pose.q_cw).toRotationMatrix();
}

void setPose(const Eigen::Matrix3d& R_cw, const Eigen::Vector3d& t_cw, SfmPose* pose) {
  Eigen::Map<Eigen::Quaterniond>(pose->q_cw) = Eigen::Quaterniond(R_cw).normalized();
  Eigen::Map<Eigen::Vector3d>(pose->t_cw) = t_cw;
  pose->solved = true;
}

struct PairCandidate {
  std::vector<int64_t> ids;
  std::vector<cv::Point2d> older, newer;
  double mean_parallax = 0.0;
};

PairCandidate matchPair(const FrameFeatures& older, const FrameFeatures& newer) {
  PairCandidate pair;
  double sum = 0.0;
  for (const auto& [id, x_old] : older) {
    auto it = newer.find(id);
    if (it == newer.end()) continue;
    pair.ids.push_back(id);
    pair.older.emplace_back(x_old.x(), x_old.y());
    pair.newer.emplace_back(it->second.x(), it->second.y());
    sum += (it->second - x_old).norm();
  }
  if (!pair.ids.empty()) pair.mean_parallax = sum / pair.ids.size();
  return pair;
}

// Median displacement left after the best rotation-only fit of the pair
// (bearings aligned by SVD): what only translation explains. Pure rotation,
// or a translation too small for the scene depth, leaves only noise.
double rotationFreeParallax(const PairCandidate& pair) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  std::vector<Eigen::Vector3d> older(pair.ids.size());
  for (size_t i = 0; i < pair.ids.size(); ++i) {
    older[i] = Eigen::Vector3d(pair.older[i].x, pair.older[i].y, 1.0).normalized();
    H += Eigen::Vector3d(pair.newer[i].x, pair.newer[i].y, 1.0).normalized() * older[i].transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  std::vector<double> residuals;
  for (size_t i = 0; i < pair.ids.size(); ++i) {
    const Eigen::Vector3d rotated = R * older[i];
    if (rotated.z() <= 1e-6) continue;
    residuals.push_back(
        (rotated.head<2>() / rotated.z() - Eigen::Vector2d(pair.newer[i].x, pair.newer[i].y)).norm());
  }
  if (residuals.empty()) return 0.0;
  std::nth_element(residuals.begin(), residuals.begin() + residuals.size() / 2, residuals.end());
  return residuals[residuals.size() / 2];
}

// Five-point relative pose: x_newer = R * x_older + t, |t| = 1.
bool relativePose(const PairCandidate& pair, const SfmOptions& options, Eigen::Matrix3d* R,
                  Eigen::Vector3d* t, double* translation_parallax_out, std::string* why) {
  const double translation_parallax = rotationFreeParallax(pair);
  *translation_parallax_out = translation_parallax;
  if (translation_parallax < options.min_translation_parallax) {
    std::ostringstream out;
    out << "rotation-free parallax " << translation_parallax * 460.0 << " px@460 below "
        << options.min_translation_parallax * 460.0 << " (pure rotation?)";
    *why = out.str();
    return false;
  }
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat mask, R_cv, t_cv;
  int inliers = 0;
  try {
    const cv::Mat E = cv::findEssentialMat(pair.older, pair.newer, K, cv::RANSAC, 0.999,
                                           options.max_reprojection_error / 3.0, mask);
    if (E.rows != 3 || E.cols != 3) {
      *why = "no essential matrix";
      return false;
    }
    inliers = cv::recoverPose(E, pair.older, pair.newer, K, R_cv, t_cv, mask);
  } catch (const cv::Exception& e) {
    *why = std::string("five-point failed: ") + e.err;
    return false;
  }
  const int needed = std::max(8, options.min_correspondences / 2);
  if (inliers < needed) {
    *why = "only " + std::to_string(inliers) + " five-point inliers (need " +
           std::to_string(needed) + ")";
    return false;
  }
  cv::cv2eigen(R_cv, *R);
  cv::cv2eigen(t_cv, *t);
  *t = t->normalized();
  return std::isfinite(t->x()) && std::isfinite(t->y()) && std::isfinite(t->z());
}

double maxRayAngle(const std::vector<Eigen::Matrix3d>& R_cw,
                   const std::vector<Eigen::Vector2d>& observations) {
  double best = 0.0;
  std::vector<Eigen::Vector3d> rays;
  for (size_t i = 0; i < observations.size(); ++i)
    rays.push_back((R_cw[i].transpose() * observations[i].homogeneous()).normalized());
  for (size_t i = 0; i < rays.size(); ++i)
    for (size_t j = i + 1; j < rays.size(); ++j)
      best = std::max(best, std::acos(std::min(1.0, rays[i].dot(rays[j]))));
  return best;
}

// Triangulates every feature seen by at least two solved frames. With
// retriangulate, existing landmarks are recomputed from all their views.
void triangulateFeatures(const std::vector<FrameFeatures>& frames, const std::vector<SfmPose>& poses,
                         const SfmOptions& options, bool retriangulate,
                         std::map<int64_t, Eigen::Vector3d>* landmarks) {
  std::map<int64_t, std::vector<int>> views;
  for (size_t k = 0; k < frames.size(); ++k) {
    if (!poses[k].solved) continue;
    for (const auto& entry : frames[k]) views[entry.first].push_back(static_cast<int>(k));
  }
  const double min_angle = options.min_triangulation_angle_deg * M_PI / 180.0;
  for (const auto& [id, frame_ids] : views) {
    if (frame_ids.size() < 2) continue;
    if (!retriangulate && landmarks->count(id)) continue;
    std::vector<Eigen::Matrix3d> R;
    std::vector<Eigen::Vector3d> t;
    std::vector<Eigen::Vector2d> obs;
    for (int k : frame_ids) {
      R.push_back(rotationOf(poses[k]));
      t.push_back(Eigen::Map<const Eigen::Vector3d>(poses[k].t_cw));
      obs.push_back(frames[k].at(id));
    }
    bool ok = maxRayAngle(R, obs) >= min_angle;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    if (ok) {
      point = triangulateDlt(R, t, obs);
      ok = point.allFinite();
    }
    for (size_t i = 0; ok && i < frame_ids.size(); ++i)
      ok = sfmReprojectionError(poses[frame_ids[i]], point, obs[i]) <=
           options.max_reprojection_error;
    if (ok)
      (*landmarks)[id] = point;
    else if (retriangulate)
      landmarks->erase(id);
  }
}

bool placeByPnp(const FrameFeatures& features, const std::map<int64_t, Eigen::Vector3d>& landmarks,
                const SfmPose& guess, const SfmOptions& options, SfmPose* pose, std::string* why) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (const auto& [id, obs] : features) {
    auto it = landmarks.find(id);
    if (it == landmarks.end()) continue;
    object.emplace_back(it->second.x(), it->second.y(), it->second.z());
    image.emplace_back(obs.x(), obs.y());
  }
  if (static_cast<int>(object.size()) < std::max(6, options.min_pnp_points)) {
    *why = "sees only " + std::to_string(object.size()) + " landmarks (need " +
           std::to_string(options.min_pnp_points) + ")";
    return false;
  }
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat R_guess, rvec, tvec;
  cv::eigen2cv(rotationOf(guess), R_guess);
  cv::Rodrigues(R_guess, rvec);
  cv::eigen2cv(Eigen::Vector3d(Eigen::Map<const Eigen::Vector3d>(guess.t_cw)), tvec);
  std::vector<int> inliers;
  bool ok = false;
  try {
    ok = cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, true, 100,
                            static_cast<float>(options.max_reprojection_error), 0.99, inliers,
                            cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception& e) {
    *why = std::string("PnP failed: ") + e.err;
    return false;
  }
  // A consensus of a third is enough for a first placement: landmarks made
  // from a narrow pair can be off by a few pixels elsewhere; the final
  // retriangulation and bundle adjustment clean them up.
  const int needed = std::max(std::max(6, options.min_pnp_points), static_cast<int>(object.size()) / 3);
  if (!ok || static_cast<int>(inliers.size()) < needed) {
    *why = "PnP found " + std::to_string(inliers.size()) + " inliers of " +
           std::to_string(object.size());
    return false;
  }
  cv::Mat R_cv;
  cv::Rodrigues(rvec, R_cv);
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(R_cv, R);
  cv::cv2eigen(tvec, t);
  if (!R.allFinite() || !t.allFinite()) {
    *why = "PnP returned a non-finite pose";
    return false;
  }
  setPose(R, t, pose);
  return true;
}

bool validInput(const std::vector<FrameFeatures>& frames, std::string* reason) {
  if (frames.size() < 3) {
    *reason = "SfM needs at least 3 frames, got " + std::to_string(frames.size());
    return false;
  }
  for (size_t k = 0; k < frames.size(); ++k)
    for (const auto& [id, x] : frames[k])
      if (!x.allFinite()) {
        *reason = "feature " + std::to_string(id) + " in frame " + std::to_string(k) +
                  " has non-finite coordinates";
        return false;
      }
  return true;
}

// Solves the window from one pair: the pair's relative pose, its landmarks,
// the other frames placed outward by PnP (between the pair, on to the
// latest, then back before it), and the bundle adjustment.
bool solveFromPair(const std::vector<FrameFeatures>& frames, int reference, int partner,
                   const Eigen::Matrix3d& R_rel, const Eigen::Vector3d& t_rel, const SfmOptions& options,
                   SfmResult* result, std::string* reason) {
  const int n = static_cast<int>(frames.size());
  const int latest = n - 1;
  std::vector<SfmPose> poses(n);
  setPose(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), &poses[reference]);
  setPose(R_rel, t_rel, &poses[partner]);
  std::map<int64_t, Eigen::Vector3d> landmarks;
  triangulateFeatures(frames, poses, options, false, &landmarks);

  std::vector<int> order;
  for (int k = reference + 1; k <= latest; ++k)
    if (k != partner) order.push_back(k);
  for (int k = reference - 1; k >= 0; --k) order.push_back(k);
  for (int k : order) {
    const int neighbour = k > reference ? k - 1 : k + 1;
    std::string why;
    if (!placeByPnp(frames[k], landmarks, poses[neighbour], options, &poses[k], &why)) {
      if (k < reference && options.min_frames > 0 && latest - k >= options.min_frames) {
        // The frames from k + 1 on stand by themselves: solve those alone.
        const std::vector<FrameFeatures> newer(frames.begin() + k + 1, frames.end());
        SfmOptions all = options;
        all.min_frames = 0;
        if (!solveWindowSfm(newer, all, result, reason)) return false;
        result->first_frame = k + 1;
        return true;
      }
      *reason = "SfM cannot place frame " + std::to_string(k) + ": " + why;
      return false;
    }
    // Every new view sharpens the landmarks made from narrower baselines.
    triangulateFeatures(frames, poses, options, true, &landmarks);
  }

  SfmBundleStats stats;
  if (!bundleAdjustWindow(frames, reference, partner, options, &poses, &landmarks, &stats, reason))
    return false;
  if (static_cast<int>(landmarks.size()) < options.min_pnp_points) {
    *reason = "SfM kept only " + std::to_string(landmarks.size()) + " landmarks after BA";
    return false;
  }

  result->q_wc.assign(n, Eigen::Quaterniond::Identity());
  result->p_wc.assign(n, Eigen::Vector3d::Zero());
  for (int k = 0; k < n; ++k) {
    const Eigen::Quaterniond q_cw(Eigen::Map<const Eigen::Quaterniond>(poses[k].q_cw));
    result->q_wc[k] = q_cw.conjugate().normalized();
    result->p_wc[k] = -(result->q_wc[k] * Eigen::Map<const Eigen::Vector3d>(poses[k].t_cw));
  }
  result->landmarks = std::move(landmarks);
  result->first_frame = 0;
  result->reference_frame = reference;
  result->partner_frame = partner;
  result->reprojection_rms = stats.reprojection_rms;
  result->num_observations = stats.num_observations;
  return true;
}

}  // namespace

bool solveWindowSfm(const std::vector<FrameFeatures>& frames, const SfmOptions& options,
                    SfmResult* result, std::string* reason) {
  std::string scratch;
  if (!reason) reason = &scratch;
  if (!result) {
    *reason = "SfM called without a result";
    return false;
  }
  if (!validInput(frames, reason)) return false;
  const int n = static_cast<int>(frames.size());
  const int latest = n - 1;
  const int min_shared = std::max(8, options.min_correspondences);

  // The pair: VINS-Fusion's choice first, the oldest frame that qualifies
  // with the latest (the widest baseline). Where tracks are short (forward
  // motion past near walls, movers occluding) that pair may not exist, or
  // too few of its landmarks reach the frames between: then the next pair,
  // newest first, the others chained to it. The first reason is reported.
  int most_shared = 0;
  double most_parallax = 0.0;
  std::string first_why, five_point_why;
  int pairs_tried = 0;
  for (int partner = latest; partner > 0; --partner) {
    for (int reference = 0; reference < partner; ++reference) {
      const PairCandidate pair = matchPair(frames[reference], frames[partner]);
      if (partner == latest) most_shared = std::max(most_shared, static_cast<int>(pair.ids.size()));
      if (static_cast<int>(pair.ids.size()) < min_shared) continue;
      if (partner == latest) most_parallax = std::max(most_parallax, pair.mean_parallax);
      if (pair.mean_parallax < options.min_parallax) continue;
      Eigen::Matrix3d R_rel;
      Eigen::Vector3d t_rel;
      double translation_parallax = 0.0;
      std::string why;
      if (!relativePose(pair, options, &R_rel, &t_rel, &translation_parallax, &why)) {
        if (five_point_why.empty()) five_point_why = why;
        if (++pairs_tried >= options.max_pairs_tried) break;
        continue;
      }
      if (solveFromPair(frames, reference, partner, R_rel, t_rel, options, result, &why)) {
        if (result->first_frame == 0) {
          result->pair_parallax = pair.mean_parallax;
          result->pair_translation_parallax = translation_parallax;
        }
        return true;
      }
      if (first_why.empty()) first_why = why;
      if (++pairs_tried >= options.max_pairs_tried) break;
    }
    if (!options.pair_inside_window || pairs_tried >= options.max_pairs_tried) break;
  }
  std::ostringstream out;
  if (!first_why.empty())
    out << first_why;
  else if (most_shared < min_shared)
    out << "too few features: at most " << most_shared << " shared with the latest frame (need "
        << options.min_correspondences << ")";
  else if (five_point_why.empty())
    out << "not enough parallax: best " << most_parallax * 460.0 << " px@460, need "
        << options.min_parallax * 460.0;
  else
    out << "no frame pair for five-point: " << five_point_why;
  if (options.pair_inside_window) out << " (no pair inside the window either)";
  *reason = out.str();
  return false;
}

}  // namespace e2vins
