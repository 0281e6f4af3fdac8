// Camera models: project/lift round trips, analytic Jacobians, YAML files.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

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

// Own values; the image stays inside the monotonic part of each distortion.
std::shared_ptr<CameraModel> rationalPinhole() {
  // width, height, fx, fy, cx, cy, k1..k6, p1, p2
  return std::make_shared<PinholeFullCamera>(
      PinholeFullCamera::Params{752, 480, 460, 461.5, 375, 240, 0.32, -0.06, 0.004, 0.55, -0.03, 0.002, -4e-4, 3e-4});
}

// width, height, xi, k1, k2, p1, p2, gamma1, gamma2, u0, v0
std::shared_ptr<CameraModel> meiNarrow() {  // xi > 1: the image is a disc, here wider than the sensor
  return std::make_shared<MeiCamera>(MeiCamera::Params{752, 480, 2.2, -0.12, 0.35, 3e-4, -2e-4, 1200, 1195, 368, 244});
}
std::shared_ptr<CameraModel> meiParabolic() {  // xi = 1, corners about 125 degrees off the axis
  return std::make_shared<MeiCamera>(MeiCamera::Params{640, 640, 1.0, -0.04, 0.008, 2e-4, 1e-4, 250, 251, 320, 319.5});
}
std::shared_ptr<CameraModel> meiSubParabolic() {  // xi < 1
  return std::make_shared<MeiCamera>(MeiCamera::Params{640, 480, 0.6, -0.08, 0.01, -1e-4, 2e-4, 330, 329, 321, 238});
}

std::vector<std::shared_ptr<CameraModel>> meiCameras() { return {meiNarrow(), meiParabolic(), meiSubParabolic()}; }

// Unit direction theta from the optical axis, phi around it.
Eigen::Vector3d direction(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

double degrees(double radians) { return radians * 180 / M_PI; }

// lift(project(P)) is P's direction for 3-D points whose pixel is in the
// image; returns the largest angle from the axis that was checked.
double expectLiftOfProjectKeepsDirection(const CameraModel& camera) {
  double widest = 0;
  for (double theta = 0; theta < M_PI; theta += M_PI / 90)
    for (double phi = -M_PI; phi < M_PI; phi += M_PI / 12)
      for (double depth : {0.3, 4.0, 250.0}) {
        const Eigen::Vector3d point = depth * direction(theta, phi);
        Eigen::Vector2d pixel;
        if (!camera.project(point, &pixel)) continue;
        if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() > camera.width() || pixel.y() > camera.height()) continue;
        const Eigen::Vector3d ray = camera.lift(pixel);
        EXPECT_LT((ray.normalized() - point.normalized()).norm(), 1e-9)
            << camera.typeName() << " theta " << degrees(theta) << " phi " << degrees(phi);
        if (ray.z() > 0) {
          EXPECT_NEAR(ray.z(), 1.0, 1e-12);
        }
        widest = std::max(widest, theta);
      }
  return widest;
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

TEST(PinholeFullCamera, ProjectOfLiftIsIdentityOverTheImage) { expectRoundTrip(*rationalPinhole()); }
TEST(PinholeFullCamera, JacobianMatchesFiniteDifferences) { expectJacobianMatchesFiniteDifferences(*rationalPinhole()); }
TEST(PinholeFullCamera, LiftOfProjectKeepsTheDirection) {
  EXPECT_GT(degrees(expectLiftOfProjectKeepsDirection(*rationalPinhole())), 50);
}

// OpenCV's projectPoints with 8 coefficients is the reference for this model.
TEST(PinholeFullCamera, ProjectsAsOpenCvRationalModel) {
  const auto camera = rationalPinhole();
  const auto& p = static_cast<const PinholeFullCamera&>(*camera).params();
  const cv::Matx33d K(p.fx, 0, p.cx, 0, p.fy, p.cy, 0, 0, 1);
  const std::vector<double> dist = {p.k1, p.k2, p.p1, p.p2, p.k3, p.k4, p.k5, p.k6};  // OpenCV's order
  std::vector<cv::Point3d> points;
  for (double x = -0.9; x <= 0.9; x += 0.15)
    for (double y = -0.6; y <= 0.6; y += 0.15) points.emplace_back(x * 2, y * 2, 2.0);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, expected);
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d pixel;
    ASSERT_TRUE(camera->project(Eigen::Vector3d(points[i].x, points[i].y, points[i].z), &pixel));
    EXPECT_LT((pixel - Eigen::Vector2d(expected[i].x, expected[i].y)).norm(), 1e-9) << points[i];
  }
}

TEST(PinholeFullCamera, WithoutK3ToK6ItIsThePinholeModel) {
  const auto pinhole = davisLikePinhole();
  const auto& p = static_cast<const PinholeCamera&>(*pinhole).params();
  const PinholeFullCamera full({p.width, p.height, p.fx, p.fy, p.cx, p.cy, p.k1, p.k2, 0, 0, 0, 0, p.p1, p.p2});
  for (const Eigen::Vector3d& point : {Eigen::Vector3d(0.3, -0.2, 1.0), Eigen::Vector3d(-0.5, 0.4, 1.3)}) {
    Eigen::Vector2d a, b;
    ASSERT_TRUE(pinhole->project(point, &a));
    ASSERT_TRUE(full.project(point, &b));
    EXPECT_LT((a - b).norm(), 1e-12);
  }
}

TEST(PinholeFullCamera, RefusesPointsBehindTheCameraOrPastThePoleOfTheRationalTerm) {
  const PinholeFullCamera camera({100, 100, 50, 50, 50, 50, 0, 0, 0, -1.0, 0, 0, 0, 0});  // denominator 1 - r2
  Eigen::Vector2d pixel;
  EXPECT_FALSE(camera.project(Eigen::Vector3d(0.1, 0.2, -1.0), &pixel));
  EXPECT_FALSE(camera.project(Eigen::Vector3d(1.5, 0.0, 1.0), &pixel));
  EXPECT_TRUE(camera.project(Eigen::Vector3d(0.5, 0.0, 1.0), &pixel));
}

TEST(MeiCamera, ProjectOfLiftIsIdentityOverTheImage) {
  for (const auto& camera : meiCameras()) expectRoundTrip(*camera);
}

TEST(MeiCamera, JacobianMatchesFiniteDifferences) {
  for (const auto& camera : meiCameras()) expectJacobianMatchesFiniteDifferences(*camera);
}

TEST(MeiCamera, LiftOfProjectKeepsTheDirectionPastNinetyDegrees) {
  EXPECT_GT(degrees(expectLiftOfProjectKeepsDirection(*meiNarrow())), 20);
  EXPECT_GT(degrees(expectLiftOfProjectKeepsDirection(*meiParabolic())), 120);
  EXPECT_GT(degrees(expectLiftOfProjectKeepsDirection(*meiSubParabolic())), 70);
}

// Without distortion, the closed-form lift inverts the unified projection
// over its whole one-to-one domain, for xi on either side of 1.
TEST(MeiCamera, ClosedFormLiftInvertsTheProjectionUpToTheFold) {
  for (double xi : {0.0, 0.35, 1.0, 1.6, 3.6}) {
    const MeiCamera camera({1000, 1000, xi, 0, 0, 0, 0, 300, 300, 500, 500});
    const double fold = std::acos(-(xi <= 1 ? xi : 1 / xi));
    for (double theta = 0; theta < fold - 0.01; theta += 0.01)
      for (double phi : {-2.5, -0.3, 0.0, 1.1, 2.9}) {
        const Eigen::Vector3d point = 3.0 * direction(theta, phi);
        Eigen::Vector2d pixel;
        ASSERT_TRUE(camera.project(point, &pixel)) << "xi " << xi << " theta " << degrees(theta);
        EXPECT_LT((camera.lift(pixel).normalized() - point.normalized()).norm(), 1e-9)
            << "xi " << xi << " theta " << degrees(theta);
      }
    Eigen::Vector2d pixel;  // past the fold; for xi = 1 only straight back
    EXPECT_FALSE(camera.project(xi == 1.0 ? Eigen::Vector3d(0, 0, -2) : direction(fold + 0.01, 0.4), &pixel))
        << "xi " << xi;
  }
}

TEST(MeiCamera, RefusesTheOriginAndLiftsPixelsOutsideTheImageDiscToItsRim) {
  const MeiCamera camera({1000, 1000, 2.0, 0, 0, 0, 0, 300, 300, 500, 500});  // disc radius 300 / sqrt(3)
  Eigen::Vector2d pixel;
  EXPECT_FALSE(camera.project(Eigen::Vector3d::Zero(), &pixel));
  const Eigen::Vector3d rim = camera.lift(Eigen::Vector2d(999, 500)).normalized();
  EXPECT_NEAR(rim.z(), -0.5, 1e-12);  // cos of the fold angle is -1 / xi
  EXPECT_NEAR(rim.y(), 0.0, 1e-12);
  EXPECT_GT(rim.x(), 0.0);
}

TEST(MeiCamera, FocalLengthIsPixelsPerRadianAtTheCentre) {
  for (const auto& camera : meiCameras()) {
    Eigen::Vector2d centre, off_axis;
    ASSERT_TRUE(camera->project(Eigen::Vector3d(0, 0, 1), &centre));
    ASSERT_TRUE(camera->project(direction(1e-5, 0.0), &off_axis));
    const auto& p = static_cast<const MeiCamera&>(*camera).params();
    EXPECT_NEAR((off_axis - centre).x() / 1e-5, p.gamma1 / (1 + p.xi), 1e-3);
    EXPECT_NEAR(camera->focalLength(), 0.5 * (p.gamma1 + p.gamma2) / (1 + p.xi), 1e-12);
  }
}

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
  for (const auto& camera : {davisLikePinhole(), fisheye(), rationalPinhole(), meiNarrow(), meiParabolic()}) {
    const std::string path = testing::TempDir() + "/cam_" + camera->typeName() + ".yaml";
    writeCameraModel(*camera, "test_cam", path);
    const auto loaded = loadCameraModel(path);
    ASSERT_EQ(loaded->typeName(), camera->typeName());
    EXPECT_EQ(loaded->width(), camera->width());
    const Eigen::Vector2d pixel(33.3, 44.4);
    EXPECT_LT((loaded->lift(pixel) - camera->lift(pixel)).norm(), 1e-12);
  }
}

std::string fixture(const std::string& name) { return std::string(E2VINS_FIXTURES_DIR) + "/cameras/" + name; }

// Layouts as camodocal writes them (block maps) and as people hand-write them
// (flow maps, integers, no camera_name, other key order).
TEST(CameraModelYaml, LoadsMeiFiles) {
  const auto block = std::dynamic_pointer_cast<const MeiCamera>(loadCameraModel(fixture("mei_block.yaml")));
  ASSERT_TRUE(block);
  EXPECT_EQ(block->width(), 752);
  EXPECT_EQ(block->height(), 480);
  const MeiCamera::Params& b = block->params();
  EXPECT_EQ(b.xi, 2.2);
  EXPECT_EQ(b.k1, -0.12);
  EXPECT_EQ(b.k2, 0.35);
  EXPECT_EQ(b.p1, 3e-4);
  EXPECT_EQ(b.p2, -2e-4);
  EXPECT_EQ(b.gamma1, 1200);
  EXPECT_EQ(b.gamma2, 1195);
  EXPECT_EQ(b.u0, 368);
  EXPECT_EQ(b.v0, 244);

  const auto flow = std::dynamic_pointer_cast<const MeiCamera>(loadCameraModel(fixture("mei_flow_integers.yaml")));
  ASSERT_TRUE(flow);
  EXPECT_EQ(flow->params().xi, 1.0);
  EXPECT_EQ(flow->params().k1, -0.04);
  EXPECT_EQ(flow->params().p1, 0.0);
  EXPECT_EQ(flow->params().gamma2, 251);
  EXPECT_EQ(flow->params().v0, 319.5);
}

TEST(CameraModelYaml, LoadsPinholeFullFiles) {
  const auto block =
      std::dynamic_pointer_cast<const PinholeFullCamera>(loadCameraModel(fixture("pinhole_full_block.yaml")));
  ASSERT_TRUE(block);
  EXPECT_EQ(block->width(), 752);
  const PinholeFullCamera::Params& b = block->params();
  EXPECT_EQ(b.k1, 0.32);
  EXPECT_EQ(b.k2, -0.06);
  EXPECT_EQ(b.k3, 0.004);
  EXPECT_EQ(b.k4, 0.55);
  EXPECT_EQ(b.k5, -0.03);
  EXPECT_EQ(b.k6, 0.002);
  EXPECT_EQ(b.p1, -4e-4);
  EXPECT_EQ(b.p2, 3e-4);
  EXPECT_EQ(b.fx, 460);
  EXPECT_EQ(b.fy, 461.5);
  EXPECT_EQ(b.cx, 375);
  EXPECT_EQ(b.cy, 240);

  const auto flow =
      std::dynamic_pointer_cast<const PinholeFullCamera>(loadCameraModel(fixture("pinhole_full_flow.yaml")));
  ASSERT_TRUE(flow);
  EXPECT_EQ(flow->params().k1, 0.1);
  EXPECT_EQ(flow->params().k4, 0.05);
  EXPECT_EQ(flow->params().fx, 500);
  EXPECT_EQ(flow->params().cy, 240);
}

// Writes text to a temporary calibration file; returns its path.
std::string writeCalib(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return path;
}

// Loading fails with one line naming the file and the key; returns the line.
std::string expectOneLineError(const std::string& path, const std::string& key) {
  try {
    loadCameraModel(path);
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(key), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    return message;
  }
  ADD_FAILURE() << path << " loaded, expected an error for " << key;
  return "";
}

TEST(CameraModelYaml, UnknownModelTypeNamesFileAndKeyAndTheSupportedModels) {
  const std::string path =
      writeCalib("cam_bad.yaml", "%YAML:1.0\n---\nmodel_type: SCARAMUZZA\nimage_width: 10\nimage_height: 10\n");
  const std::string message = expectOneLineError(path, "model_type");
  EXPECT_NE(message.find("PINHOLE, PINHOLE_FULL, KANNALA_BRANDT or MEI"), std::string::npos) << message;
}

TEST(CameraModelYaml, MissingKeyOfANewModelIsOneLineNamingFileAndKey) {
  const std::string head = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  expectOneLineError(writeCalib("cam_mei_no_xi.yaml",
                                head + "model_type: MEI\n"
                                       "distortion_parameters: { k1: 0, k2: 0, p1: 0, p2: 0 }\n"
                                       "projection_parameters: { gamma1: 500, gamma2: 500, u0: 320, v0: 240 }\n"),
                     "mirror_parameters.xi");
  expectOneLineError(writeCalib("cam_full_no_k6.yaml",
                                head + "model_type: PINHOLE_FULL\n"
                                       "distortion_parameters: { k1: 0, k2: 0, k3: 0, k4: 0, k5: 0, p1: 0, p2: 0 }\n"
                                       "projection_parameters: { fx: 500, fy: 500, cx: 320, cy: 240 }\n"),
                     "distortion_parameters.k6");
  expectOneLineError(writeCalib("cam_mei_negative_xi.yaml",
                                head + "model_type: MEI\nmirror_parameters: { xi: -0.5 }\n"
                                       "distortion_parameters: { k1: 0, k2: 0, p1: 0, p2: 0 }\n"
                                       "projection_parameters: { gamma1: 500, gamma2: 500, u0: 320, v0: 240 }\n"),
                     "mirror_parameters.xi");
}

}  // namespace
}  // namespace e2vins
