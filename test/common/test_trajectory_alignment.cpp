// The one trajectory aligner: known random SE(3) and Sim(3) transforms are
// recovered from exact correspondences, noise leaves the expected residual,
// and inputs that do not determine a transform are refused by name.
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "e2vins/common/trajectory_alignment.h"

namespace e2vins {
namespace {

constexpr double kExact = 1e-9;

std::vector<Eigen::Vector3d> randomTrack(std::mt19937* rng, int n) {
  std::uniform_real_distribution<double> coordinate(-20.0, 20.0);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < n; ++k) points.emplace_back(coordinate(*rng), coordinate(*rng), coordinate(*rng));
  return points;
}

Eigen::Matrix3d randomRotation(std::mt19937* rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  return Eigen::Quaterniond(unit(*rng), unit(*rng), unit(*rng), unit(*rng)).normalized().toRotationMatrix();
}

std::vector<Eigen::Vector3d> transformed(const std::vector<Eigen::Vector3d>& points, const TrajectoryAlignment& t) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& p : points) out.push_back(t.apply(p));
  return out;
}

// What the error message says, "" when nothing is thrown.
std::string refusal(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                    AlignmentKind kind) {
  try {
    alignPositions(source, target, kind);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(TrajectoryAlignment, RecoversRandomRigidTransforms) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> offset(-100.0, 100.0);
  for (int trial = 0; trial < 20; ++trial) {
    TrajectoryAlignment truth;
    truth.rotation = randomRotation(&rng);
    truth.translation = {offset(rng), offset(rng), offset(rng)};
    const std::vector<Eigen::Vector3d> source = randomTrack(&rng, 50);
    const std::vector<Eigen::Vector3d> target = transformed(source, truth);
    const TrajectoryAlignment found = alignPositions(source, target, AlignmentKind::kRigid);
    EXPECT_LT((found.rotation - truth.rotation).norm(), kExact);
    EXPECT_LT((found.translation - truth.translation).norm(), kExact);
    EXPECT_EQ(found.scale, 1.0);
    EXPECT_LT(alignedPositionRmse(found, source, target), kExact);
  }
}

TEST(TrajectoryAlignment, RecoversRandomSimilarityTransforms) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> offset(-100.0, 100.0), log_scale(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    TrajectoryAlignment truth;
    truth.rotation = randomRotation(&rng);
    truth.translation = {offset(rng), offset(rng), offset(rng)};
    truth.scale = std::exp(log_scale(rng));
    const std::vector<Eigen::Vector3d> source = randomTrack(&rng, 50);
    const std::vector<Eigen::Vector3d> target = transformed(source, truth);
    const TrajectoryAlignment found = alignPositions(source, target, AlignmentKind::kSimilarity);
    EXPECT_LT((found.rotation - truth.rotation).norm(), kExact);
    EXPECT_LT((found.translation - truth.translation).norm(), kExact * truth.scale);
    EXPECT_NEAR(found.scale, truth.scale, kExact * truth.scale);
    EXPECT_LT(alignedPositionRmse(found, source, target), kExact * truth.scale);
  }
}

// A flat track (a car on a plane) still fixes the rotation, and the result
// is a rotation, not a mirror.
TEST(TrajectoryAlignment, PlanarTrackGivesAProperRotation) {
  std::mt19937 rng(13);
  std::vector<Eigen::Vector3d> source = randomTrack(&rng, 30);
  for (Eigen::Vector3d& p : source) p.z() = 0.0;
  TrajectoryAlignment truth;
  truth.rotation = randomRotation(&rng);
  truth.translation = {1.0, -2.0, 3.0};
  const TrajectoryAlignment found = alignPositions(source, transformed(source, truth), AlignmentKind::kRigid);
  EXPECT_NEAR(found.rotation.determinant(), 1.0, kExact);
  EXPECT_LT((found.rotation - truth.rotation).norm(), kExact);
}

TEST(TrajectoryAlignment, NoisyTargetsLeaveTheNoiseAsResidual) {
  std::mt19937 rng(14);
  std::normal_distribution<double> noise(0.0, 0.01);
  const std::vector<Eigen::Vector3d> source = randomTrack(&rng, 2000);
  std::vector<Eigen::Vector3d> target = source;
  for (Eigen::Vector3d& p : target) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  const TrajectoryAlignment found = alignPositions(source, target, AlignmentKind::kRigid);
  EXPECT_NEAR(alignedPositionRmse(found, source, target), 0.01 * std::sqrt(3.0), 0.001);
}

TEST(TrajectoryAlignment, RefusesInputsThatDoNotDetermineATransform) {
  std::mt19937 rng(15);
  const std::vector<Eigen::Vector3d> track = randomTrack(&rng, 10);
  const std::vector<Eigen::Vector3d> shorter(track.begin(), track.begin() + 9);
  EXPECT_NE(refusal(track, shorter, AlignmentKind::kRigid).find("want as many"), std::string::npos);

  const std::vector<Eigen::Vector3d> two(track.begin(), track.begin() + 2);
  EXPECT_NE(refusal(two, two, AlignmentKind::kRigid).find("want at least 3"), std::string::npos);

  std::vector<Eigen::Vector3d> with_nan = track;
  with_nan[4].y() = std::nan("");
  EXPECT_NE(refusal(with_nan, track, AlignmentKind::kSimilarity).find("non-finite position at pair 4"),
            std::string::npos);

  const std::vector<Eigen::Vector3d> coincident(10, Eigen::Vector3d(1.0, 2.0, 3.0));
  for (AlignmentKind kind : {AlignmentKind::kRigid, AlignmentKind::kSimilarity}) {
    EXPECT_NE(refusal(coincident, track, kind).find("coincident or collinear"), std::string::npos);
    EXPECT_NE(refusal(track, coincident, kind).find("coincident or collinear"), std::string::npos);
  }

  std::vector<Eigen::Vector3d> line;
  for (int k = 0; k < 10; ++k) line.push_back(Eigen::Vector3d(1.0, 2.0, 3.0) + 0.7 * k * Eigen::Vector3d(1, -1, 2));
  EXPECT_NE(refusal(line, line, AlignmentKind::kRigid).find("coincident or collinear"), std::string::npos);
}

}  // namespace
}  // namespace e2vins
