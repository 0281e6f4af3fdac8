#include "e2vins/common/camera_model.h"

#include <cmath>
#include <fstream>

#include <Eigen/LU>
#include <stdexcept>

#include "e2vins/common/yaml_reader.h"

namespace e2vins {
namespace {

constexpr int kMaxNewtonIterations = 30;
constexpr double kNewtonTolerance = 1e-14;

// Rays with z > 0 are scaled to the z = 1 plane, others normalized.
Eigen::Vector3d scaleRay(const Eigen::Vector3d& ray) {
  if (ray.z() > 1e-9) return ray / ray.z();
  return ray.normalized();
}

}  // namespace

// ---------------------------------------------------------------- pinhole

PinholeCamera::PinholeCamera(const Params& params) : CameraModel(params.width, params.height), p_(params) {
  if (params.fx <= 0 || params.fy <= 0) throw std::invalid_argument("PinholeCamera: fx and fy must be > 0");
}

Eigen::Vector2d PinholeCamera::distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian) const {
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = p_.k1 * r2 + p_.k2 * r2 * r2;
  const double xd = x + x * radial + 2 * p_.p1 * x * y + p_.p2 * (r2 + 2 * x * x);
  const double yd = y + y * radial + p_.p1 * (r2 + 2 * y * y) + 2 * p_.p2 * x * y;
  if (jacobian) {
    const double dradial_dr2 = p_.k1 + 2 * p_.k2 * r2;  // d radial / d r2; d r2 / dx = 2x
    (*jacobian)(0, 0) = 1 + radial + x * dradial_dr2 * 2 * x + 2 * p_.p1 * y + 6 * p_.p2 * x;
    (*jacobian)(0, 1) = x * dradial_dr2 * 2 * y + 2 * p_.p1 * x + 2 * p_.p2 * y;
    (*jacobian)(1, 0) = y * dradial_dr2 * 2 * x + 2 * p_.p1 * x + 2 * p_.p2 * y;
    (*jacobian)(1, 1) = 1 + radial + y * dradial_dr2 * 2 * y + 6 * p_.p1 * y + 2 * p_.p2 * x;
  }
  return {xd, yd};
}

Eigen::Vector3d PinholeCamera::lift(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d distorted((pixel.x() - p_.cx) / p_.fx, (pixel.y() - p_.cy) / p_.fy);
  // Newton on distort(xy) = distorted, starting from the distorted point.
  Eigen::Vector2d xy = distorted;
  Eigen::Matrix2d jacobian;
  for (int i = 0; i < kMaxNewtonIterations; ++i) {
    const Eigen::Vector2d error = distort(xy, &jacobian) - distorted;
    if (error.squaredNorm() < kNewtonTolerance * kNewtonTolerance) break;
    xy -= jacobian.inverse() * error;
  }
  return {xy.x(), xy.y(), 1.0};
}

bool PinholeCamera::project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const {
  if (point.z() <= 1e-9) return false;
  const Eigen::Vector2d d = distort(point.head<2>() / point.z());
  *pixel = {p_.fx * d.x() + p_.cx, p_.fy * d.y() + p_.cy};
  return true;
}

bool PinholeCamera::projectWithJacobian(const Eigen::Vector3d& point, Eigen::Vector2d* pixel,
                                        Eigen::Matrix<double, 2, 3>* jacobian) const {
  if (point.z() <= 1e-9) return false;
  const double inv_z = 1.0 / point.z();
  const Eigen::Vector2d xy = point.head<2>() * inv_z;
  Eigen::Matrix2d d_distort;
  const Eigen::Vector2d d = distort(xy, &d_distort);
  *pixel = {p_.fx * d.x() + p_.cx, p_.fy * d.y() + p_.cy};
  Eigen::Matrix<double, 2, 3> d_xy;
  d_xy << inv_z, 0, -xy.x() * inv_z, 0, inv_z, -xy.y() * inv_z;
  const Eigen::Matrix2d focal = Eigen::Vector2d(p_.fx, p_.fy).asDiagonal();
  *jacobian = focal * d_distort * d_xy;
  return true;
}

// ---------------------------------------------------------- Kannala-Brandt

KannalaBrandtCamera::KannalaBrandtCamera(const Params& params)
    : CameraModel(params.width, params.height), p_(params) {
  if (params.mu <= 0 || params.mv <= 0) throw std::invalid_argument("KannalaBrandtCamera: mu and mv must be > 0");
}

namespace {
// theta_d(theta) and its derivative for the equidistant polynomial.
double distortTheta(const KannalaBrandtCamera::Params& p, double theta, double* derivative) {
  const double t2 = theta * theta;
  const double t4 = t2 * t2, t6 = t4 * t2, t8 = t4 * t4;
  if (derivative) *derivative = 1 + 3 * p.k2 * t2 + 5 * p.k3 * t4 + 7 * p.k4 * t6 + 9 * p.k5 * t8;
  return theta * (1 + p.k2 * t2 + p.k3 * t4 + p.k4 * t6 + p.k5 * t8);
}
}  // namespace

Eigen::Vector3d KannalaBrandtCamera::lift(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d m((pixel.x() - p_.u0) / p_.mu, (pixel.y() - p_.v0) / p_.mv);
  const double theta_d = m.norm();
  if (theta_d < 1e-12) return {0, 0, 1};
  double theta = theta_d;
  for (int i = 0; i < kMaxNewtonIterations; ++i) {
    double derivative = 1;
    const double error = distortTheta(p_, theta, &derivative) - theta_d;
    if (std::abs(error) < kNewtonTolerance) break;
    theta -= error / derivative;
  }
  const double sin_theta = std::sin(theta);
  return scaleRay({sin_theta * m.x() / theta_d, sin_theta * m.y() / theta_d, std::cos(theta)});
}

bool KannalaBrandtCamera::project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const {
  Eigen::Matrix<double, 2, 3> unused;
  return projectWithJacobian(point, pixel, &unused);
}

bool KannalaBrandtCamera::projectWithJacobian(const Eigen::Vector3d& point, Eigen::Vector2d* pixel,
                                              Eigen::Matrix<double, 2, 3>* jacobian) const {
  const double X = point.x(), Y = point.y(), Z = point.z();
  const double r2 = X * X + Y * Y;
  const double r = std::sqrt(r2);
  if (r < 1e-12 * std::max(1.0, std::abs(Z))) {
    if (Z <= 0) return false;
    // On the optical axis the model is locally a pinhole with focal mu, mv.
    *pixel = {p_.u0, p_.v0};
    *jacobian << p_.mu / Z, 0, 0, 0, p_.mv / Z, 0;
    return true;
  }
  const double rho2 = r2 + Z * Z;
  const double theta = std::atan2(r, Z);
  double dtd = 1;
  const double td = distortTheta(p_, theta, &dtd);
  const double cx = X / r, cy = Y / r;
  *pixel = {p_.mu * td * cx + p_.u0, p_.mv * td * cy + p_.v0};
  const Eigen::Vector3d dtheta(Z * X / (r * rho2), Z * Y / (r * rho2), -r / rho2);
  const double r3 = r2 * r;
  const Eigen::Vector3d dcx(Y * Y / r3, -X * Y / r3, 0);
  const Eigen::Vector3d dcy(-X * Y / r3, X * X / r3, 0);
  jacobian->row(0) = p_.mu * (dtd * cx * dtheta + td * dcx).transpose();
  jacobian->row(1) = p_.mv * (dtd * cy * dtheta + td * dcy).transpose();
  return true;
}

// ---------------------------------------------------------------- YAML I/O

std::shared_ptr<const CameraModel> loadCameraModel(const std::string& calib_path) {
  YamlReader yaml(calib_path);
  const std::string type = yaml.requireString("model_type");
  const int width = yaml.requireInt("image_width", 1, 100000);
  const int height = yaml.requireInt("image_height", 1, 100000);
  if (type == "PINHOLE") {
    PinholeCamera::Params p;
    p.width = width;
    p.height = height;
    p.k1 = yaml.requireDouble("distortion_parameters.k1");
    p.k2 = yaml.requireDouble("distortion_parameters.k2");
    p.p1 = yaml.requireDouble("distortion_parameters.p1");
    p.p2 = yaml.requireDouble("distortion_parameters.p2");
    p.fx = yaml.requireDouble("projection_parameters.fx", 1e-6, 1e9);
    p.fy = yaml.requireDouble("projection_parameters.fy", 1e-6, 1e9);
    p.cx = yaml.requireDouble("projection_parameters.cx");
    p.cy = yaml.requireDouble("projection_parameters.cy");
    return std::make_shared<PinholeCamera>(p);
  }
  if (type == "KANNALA_BRANDT") {
    KannalaBrandtCamera::Params p;
    p.width = width;
    p.height = height;
    p.k2 = yaml.requireDouble("projection_parameters.k2");
    p.k3 = yaml.requireDouble("projection_parameters.k3");
    p.k4 = yaml.requireDouble("projection_parameters.k4");
    p.k5 = yaml.requireDouble("projection_parameters.k5");
    p.mu = yaml.requireDouble("projection_parameters.mu", 1e-6, 1e9);
    p.mv = yaml.requireDouble("projection_parameters.mv", 1e-6, 1e9);
    p.u0 = yaml.requireDouble("projection_parameters.u0");
    p.v0 = yaml.requireDouble("projection_parameters.v0");
    return std::make_shared<KannalaBrandtCamera>(p);
  }
  yaml.fail("model_type", "unsupported camera model '" + type + "' (PINHOLE or KANNALA_BRANDT)");
  return nullptr;
}

void writeCameraModel(const CameraModel& model, const std::string& camera_name, const std::string& calib_path) {
  std::ofstream out(calib_path);
  if (!out) throw std::runtime_error(calib_path + ": cannot open for writing");
  out.precision(17);
  out << "%YAML:1.0\n---\n";
  out << "model_type: " << model.typeName() << "\n";
  out << "camera_name: " << camera_name << "\n";
  out << "image_width: " << model.width() << "\nimage_height: " << model.height() << "\n";
  if (const auto* pin = dynamic_cast<const PinholeCamera*>(&model)) {
    const auto& p = pin->params();
    out << "distortion_parameters:\n   k1: " << p.k1 << "\n   k2: " << p.k2 << "\n   p1: " << p.p1
        << "\n   p2: " << p.p2 << "\n";
    out << "projection_parameters:\n   fx: " << p.fx << "\n   fy: " << p.fy << "\n   cx: " << p.cx
        << "\n   cy: " << p.cy << "\n";
  } else if (const auto* kb = dynamic_cast<const KannalaBrandtCamera*>(&model)) {
    const auto& p = kb->params();
    out << "projection_parameters:\n   k2: " << p.k2 << "\n   k3: " << p.k3 << "\n   k4: " << p.k4
        << "\n   k5: " << p.k5 << "\n   mu: " << p.mu << "\n   mv: " << p.mv << "\n   u0: " << p.u0
        << "\n   v0: " << p.v0 << "\n";
  } else {
    throw std::runtime_error(calib_path + ": cannot write camera model " + model.typeName());
  }
  if (!out) throw std::runtime_error(calib_path + ": write failed");
}

}  // namespace e2vins
