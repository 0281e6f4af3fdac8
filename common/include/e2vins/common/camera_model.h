// Camera models read from VINS-Fusion style calibration YAMLs:
//   model_type: PINHOLE         (radial-tangential k1 k2 p1 p2)
//   model_type: PINHOLE_FULL    (rational radial k1..k6 + tangential p1 p2, OpenCV's full model)
//   model_type: KANNALA_BRANDT  (equidistant fisheye k2 k3 k4 k5, mu mv u0 v0)
//   model_type: MEI             (unified omnidirectional xi + radial-tangential, gamma1 gamma2 u0 v0)
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

namespace e2vins {

class CameraModel {
 public:
  virtual ~CameraModel() = default;

  virtual std::string typeName() const = 0;
  int width() const { return width_; }
  int height() const { return height_; }

  // Pixel -> ray in the camera frame (undistorted). The ray is scaled so that
  // z = 1 whenever z > 0 (pinhole always; fisheye within 90 deg of the axis),
  // otherwise it is a unit vector.
  virtual Eigen::Vector3d lift(const Eigen::Vector2d& pixel) const = 0;

  // Camera-frame point -> distorted pixel. Returns false when the point cannot
  // be projected (behind the camera for pinhole, at the origin).
  virtual bool project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const = 0;

  // Same, with the 2x3 Jacobian d pixel / d point.
  virtual bool projectWithJacobian(const Eigen::Vector3d& point, Eigen::Vector2d* pixel,
                                   Eigen::Matrix<double, 2, 3>* jacobian) const = 0;

  // Undistorted normalized coordinates (x/z, y/z) of a pixel.
  Eigen::Vector2d undistort(const Eigen::Vector2d& pixel) const {
    const Eigen::Vector3d ray = lift(pixel);
    return ray.head<2>() / ray.z();
  }

  // A representative focal length in pixels (for thresholds given in pixels).
  virtual double focalLength() const = 0;

 protected:
  CameraModel(int width, int height) : width_(width), height_(height) {}

 private:
  int width_;
  int height_;
};

class PinholeCamera : public CameraModel {
 public:
  struct Params {
    int width = 0, height = 0;
    double fx = 0, fy = 0, cx = 0, cy = 0;
    double k1 = 0, k2 = 0, p1 = 0, p2 = 0;
  };
  explicit PinholeCamera(const Params& params);

  std::string typeName() const override { return "PINHOLE"; }
  Eigen::Vector3d lift(const Eigen::Vector2d& pixel) const override;
  bool project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const override;
  bool projectWithJacobian(const Eigen::Vector3d& point, Eigen::Vector2d* pixel,
                           Eigen::Matrix<double, 2, 3>* jacobian) const override;
  double focalLength() const override { return 0.5 * (p_.fx + p_.fy); }
  const Params& params() const { return p_; }

  // Normalized undistorted -> normalized distorted, with its 2x2 Jacobian.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian = nullptr) const;

 private:
  Params p_;
};

class KannalaBrandtCamera : public CameraModel {
 public:
  struct Params {
    int width = 0, height = 0;
    double k2 = 0, k3 = 0, k4 = 0, k5 = 0;  // theta_d = theta + k2 th^3 + k3 th^5 + k4 th^7 + k5 th^9
    double mu = 0, mv = 0, u0 = 0, v0 = 0;
  };
  explicit KannalaBrandtCamera(const Params& params);

  std::string typeName() const override { return "KANNALA_BRANDT"; }
  Eigen::Vector3d lift(const Eigen::Vector2d& pixel) const override;
  bool project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const override;
  bool projectWithJacobian(const Eigen::Vector3d& point, Eigen::Vector2d* pixel,
                           Eigen::Matrix<double, 2, 3>* jacobian) const override;
  double focalLength() const override { return 0.5 * (p_.mu + p_.mv); }
  const Params& params() const { return p_; }

 private:
  Params p_;
};

// Pinhole with OpenCV's rational radial term
//   (1 + k1 r2 + k2 r4 + k3 r6) / (1 + k4 r2 + k5 r4 + k6 r6)
// and the same tangential term as PinholeCamera.
class PinholeFullCamera : public CameraModel {
 public:
  struct Params {
    int width = 0, height = 0;
    double fx = 0, fy = 0, cx = 0, cy = 0;
    double k1 = 0, k2 = 0, k3 = 0, k4 = 0, k5 = 0, k6 = 0, p1 = 0, p2 = 0;
  };
  explicit PinholeFullCamera(const Params& params);

  std::string typeName() const override { return "PINHOLE_FULL"; }
  Eigen::Vector3d lift(const Eigen::Vector2d& pixel) const override;
  bool project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const override;
  bool projectWithJacobian(const Eigen::Vector3d& point, Eigen::Vector2d* pixel,
                           Eigen::Matrix<double, 2, 3>* jacobian) const override;
  double focalLength() const override { return 0.5 * (p_.fx + p_.fy); }
  const Params& params() const { return p_; }

  // Normalized undistorted -> normalized distorted, with its 2x2 Jacobian.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian = nullptr) const;

 private:
  // The rational term has poles; points past the first one do not project.
  bool inDistortionDomain(const Eigen::Vector2d& xy) const;
  Params p_;
};

// Mei's unified model: the point goes to the unit sphere, is seen from xi
// behind the sphere's centre, then radial-tangential distortion and gamma.
class MeiCamera : public CameraModel {
 public:
  struct Params {
    int width = 0, height = 0;
    double xi = 0;
    double k1 = 0, k2 = 0, p1 = 0, p2 = 0;
    double gamma1 = 0, gamma2 = 0, u0 = 0, v0 = 0;
  };
  explicit MeiCamera(const Params& params);

  std::string typeName() const override { return "MEI"; }
  // Pixels outside the model's image circle (xi > 1) lift to its rim.
  Eigen::Vector3d lift(const Eigen::Vector2d& pixel) const override;
  // Refuses the origin and directions past the fold of the projection
  // (angle from the axis with cos < -min(xi, 1/xi)), where it is not one-to-one.
  bool project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const override;
  bool projectWithJacobian(const Eigen::Vector3d& point, Eigen::Vector2d* pixel,
                           Eigen::Matrix<double, 2, 3>* jacobian) const override;
  // Pixels per radian at the image centre: gamma is scaled by 1 + xi there.
  double focalLength() const override { return 0.5 * (p_.gamma1 + p_.gamma2) / (1 + p_.xi); }
  const Params& params() const { return p_; }

  // Undistorted -> distorted coordinates on the unified plane, with the 2x2 Jacobian.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian = nullptr) const;

 private:
  Params p_;
};

// Reads a calibration YAML. Throws std::runtime_error with one line naming
// the file and the key on a missing/invalid entry or unknown model_type.
std::shared_ptr<const CameraModel> loadCameraModel(const std::string& calib_path);

// Writes a calibration YAML in the same format (used by the simulator).
void writeCameraModel(const CameraModel& model, const std::string& camera_name,
                      const std::string& calib_path);

}  // namespace e2vins
