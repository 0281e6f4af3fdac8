// Camera models: project(lift(px)) round trip and analytic Jacobians.
#include <cstdio>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "test_cameras.h"
#include "e2vins/common/camera_model.h"

namespace e2vins {
namespace {

std::shared_ptr<CameraModel> davisLikePinhole() {
  return test::makePinhole({346, 260, 260, 258, 172.5, 131.0, -0.39, 0.17, 4e-4, -3e-4});
}

std::shared_ptr<CameraModel> fisheye() {
  return test::makeFisheye({640, 480, -0.013, 0.0021, -0.0007, 0.0001, 190.0, 191.0, 321.0, 239.0});
}

void expectRoundTrip(const CameraModel& camera) {
  double worst = 0;
  for (int v = 0; v < camera.height(); v += 5)
    for (int u = 0; u < camera.width(); u += 5) {
      const Eigen::Vector2d pixel(u + 0.25, v + 0.75);
      Eigen::Vector2d back;
      ASSERT_TRUE(camera.project(camera.lift(pixel), &back)) << u << "," << v;
      worst = std::max(worst, (back - pixel).norm());
    }
  EXPECT_LT(worst, 1e-6) << camera.typeName();
}

void expectJacobianMatchesFiniteDifferences(const CameraModel& camera) {
  for (int v = 10; v < camera.height(); v += 40)
    for (int u = 10; u < camera.width(); u += 40) {
      const Eigen::Vector3d point = camera.lift(Eigen::Vector2d(u, v)) * 2.7;
      Eigen::Vector2d pixel;
      Eigen::Matrix<double, 2, 3> analytic;
      ASSERT_TRUE(camera.projectWithJacobian(point, &pixel, &analytic));
      Eigen::Matrix<double, 2, 3> numeric;
      const double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d plus = point, minus = point;
        plus[k] += h;
        minus[k] -= h;
        Eigen::Vector2d pp, pm;
        ASSERT_TRUE(camera.project(plus, &pp));
        ASSERT_TRUE(camera.project(minus, &pm));
        numeric.col(k) = (pp - pm) / (2 * h);
      }
      EXPECT_LT((numeric - analytic).norm(), 1e-5 * std::max(1.0, analytic.norm()))
          << camera.typeName() << " at " << u << "," << v << "\n" << analytic << "\n" << numeric;
    }
}

TEST(PinholeCamera, ProjectOfLiftIsIdentityOverTheImage) { expectRoundTrip(*davisLikePinhole()); }
TEST(KannalaBrandtCamera, ProjectOfLiftIsIdentityOverTheImage) { expectRoundTrip(*fisheye()); }
TEST(PinholeCamera, JacobianMatchesFiniteDifferences) { expectJacobianMatchesFiniteDifferences(*davisLikePinhole()); }
TEST(KannalaBrandtCamera, JacobianMatchesFiniteDifferences) { expectJacobianMatchesFiniteDifferences(*fisheye()); }

TEST(PinholeCamera, UndistortedPrincipalPointIsOnAxisAndDistortionBendsCorners) {
  const auto camera = davisLikePinhole();
  const Eigen::Vector2d centre = camera->undistort(Eigen::Vector2d(172.5, 131.0));
  EXPECT_NEAR(centre.norm(), 0.0, 1e-12);
  // Barrel distortion (k1 < 0): a corner pixel lies further out once undistorted.
  const Eigen::Vector2d corner = camera->undistort(Eigen::Vector2d(0, 0));
  EXPECT_GT(corner.norm(), Eigen::Vector2d(172.5 / 260, 131.0 / 258).norm());
}

TEST(PinholeCamera, RefusesPointsBehindTheCamera) {
  Eigen::Vector2d pixel;
  EXPECT_FALSE(davisLikePinhole()->project(Eigen::Vector3d(0.1, 0.2, -1.0), &pixel));
}

TEST(CameraModelYaml, WriteThenLoadGivesTheSameModel) {
  for (const auto& camera : {davisLikePinhole(), fisheye()}) {
    const std::string path = testing::TempDir() + "/cam_" + camera->typeName() + ".yaml";
    writeCameraModel(*camera, "test_cam", path);
    const auto loaded = loadCameraModel(path);
    ASSERT_EQ(loaded->typeName(), camera->typeName());
    EXPECT_EQ(loaded->width(), camera->width());
    const Eigen::Vector2d pixel(33.3, 44.4);
    EXPECT_LT((loaded->lift(pixel) - camera->lift(pixel)).norm(), 1e-12);
  }
}

TEST(CameraModelYaml, UnknownModelTypeNamesFileAndKey) {
  const std::string path = testing::TempDir() + "/cam_bad.yaml";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("%YAML:1.0\n---\nmodel_type: MEI\nimage_width: 10\nimage_height: 10\n", f);
  std::fclose(f);
  try {
    loadCameraModel(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("model_type"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace e2vins
