#include "e2vins/common/camera_model.h"

#include <algorithm>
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

// xy * (1 + excess(r2)) plus the (p1, p2) tangential term; excess_slope is
// d excess / d r2. Shared by every model with radial-tangential distortion;
// the excess form keeps PINHOLE's arithmetic as it was.
Eigen::Vector2d radialTangential(const Eigen::Vector2d& xy, double excess, double excess_slope, double p1,
                                 double p2, Eigen::Matrix2d* jacobian) {
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double xd = x + x * excess + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y + y * excess + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  if (jacobian) {
    // d r2 / dx = 2x, d r2 / dy = 2y.
    (*jacobian)(0, 0) = 1 + excess + x * excess_slope * 2 * x + 2 * p1 * y + 6 * p2 * x;
    (*jacobian)(0, 1) = x * excess_slope * 2 * y + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 0) = y * excess_slope * 2 * x + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 1) = 1 + excess + y * excess_slope * 2 * y + 6 * p1 * y + 2 * p2 * x;
  }
  return {xd, yd};
}

// Radial-tangential with excess k1 r2 + k2 r4 (PINHOLE and MEI).
Eigen::Vector2d distortK1K2(const Eigen::Vector2d& xy, double k1, double k2, double p1, double p2,
                            Eigen::Matrix2d* jacobian) {
  const double r2 = xy.x() * xy.x() + xy.y() * xy.y();
  return radialTangential(xy, k1 * r2 + k2 * r2 * r2, k1 + 2 * k2 * r2, p1, p2, jacobian);
}

// Newton on distort(xy) = distorted, starting from the distorted point.
template <class Distort>
Eigen::Vector2d undistortByNewton(const Eigen::Vector2d& distorted, const Distort& distort) {
  Eigen::Vector2d xy = distorted;
  Eigen::Matrix2d jacobian;
  for (int i = 0; i < kMaxNewtonIterations; ++i) {
    const Eigen::Vector2d error = distort(xy, &jacobian) - distorted;
    if (error.squaredNorm() < kNewtonTolerance * kNewtonTolerance) break;
    xy -= jacobian.inverse() * error;
  }
  return xy;
}

}  // namespace

// ---------------------------------------------------------------- pinhole

PinholeCamera::PinholeCamera(const Params& params) : CameraModel(params.width, params.height), p_(params) {
  if (params.fx <= 0 || params.fy <= 0) throw std::invalid_argument("PinholeCamera: fx and fy must be > 0");
}

Eigen::Vector2d PinholeCamera::distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian) const {
  return distortK1K2(xy, p_.k1, p_.k2, p_.p1, p_.p2, jacobian);
}

Eigen::Vector3d PinholeCamera::lift(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d distorted((pixel.x() - p_.cx) / p_.fx, (pixel.y() - p_.cy) / p_.fy);
  const Eigen::Vector2d xy =
      undistortByNewton(distorted, [this](const Eigen::Vector2d& v, Eigen::Matrix2d* j) { return distort(v, j); });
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

// ------------------------------------------------------------ pinhole full

PinholeFullCamera::PinholeFullCamera(const Params& params)
    : CameraModel(params.width, params.height), p_(params) {
  if (params.fx <= 0 || params.fy <= 0) throw std::invalid_argument("PinholeFullCamera: fx and fy must be > 0");
}

Eigen::Vector2d PinholeFullCamera::distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian) const {
  const double r2 = xy.x() * xy.x() + xy.y() * xy.y();
  const double num = 1 + r2 * (p_.k1 + r2 * (p_.k2 + r2 * p_.k3));
  const double den = 1 + r2 * (p_.k4 + r2 * (p_.k5 + r2 * p_.k6));
  const double num_slope = p_.k1 + r2 * (2 * p_.k2 + r2 * 3 * p_.k3);
  const double den_slope = p_.k4 + r2 * (2 * p_.k5 + r2 * 3 * p_.k6);
  // num / den - 1, without cancelling for small r.
  const double excess = r2 * ((p_.k1 - p_.k4) + r2 * ((p_.k2 - p_.k5) + r2 * (p_.k3 - p_.k6))) / den;
  const double excess_slope = (num_slope * den - num * den_slope) / (den * den);
  return radialTangential(xy, excess, excess_slope, p_.p1, p_.p2, jacobian);
}

bool PinholeFullCamera::inDistortionDomain(const Eigen::Vector2d& xy) const {
  const double r2 = xy.squaredNorm();
  return 1 + r2 * (p_.k4 + r2 * (p_.k5 + r2 * p_.k6)) > 1e-9;
}

Eigen::Vector3d PinholeFullCamera::lift(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d distorted((pixel.x() - p_.cx) / p_.fx, (pixel.y() - p_.cy) / p_.fy);
  const Eigen::Vector2d xy =
      undistortByNewton(distorted, [this](const Eigen::Vector2d& v, Eigen::Matrix2d* j) { return distort(v, j); });
  return {xy.x(), xy.y(), 1.0};
}

bool PinholeFullCamera::project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const {
  if (point.z() <= 1e-9) return false;
  const Eigen::Vector2d xy = point.head<2>() / point.z();
  if (!inDistortionDomain(xy)) return false;
  const Eigen::Vector2d d = distort(xy);
  *pixel = {p_.fx * d.x() + p_.cx, p_.fy * d.y() + p_.cy};
  return true;
}

bool PinholeFullCamera::projectWithJacobian(const Eigen::Vector3d& point, Eigen::Vector2d* pixel,
                                            Eigen::Matrix<double, 2, 3>* jacobian) const {
  if (point.z() <= 1e-9) return false;
  const double inv_z = 1.0 / point.z();
  const Eigen::Vector2d xy = point.head<2>() * inv_z;
  if (!inDistortionDomain(xy)) return false;
  Eigen::Matrix2d d_distort;
  const Eigen::Vector2d d = distort(xy, &d_distort);
  *pixel = {p_.fx * d.x() + p_.cx, p_.fy * d.y() + p_.cy};
  Eigen::Matrix<double, 2, 3> d_xy;
  d_xy << inv_z, 0, -xy.x() * inv_z, 0, inv_z, -xy.y() * inv_z;
  *jacobian = Eigen::Vector2d(p_.fx, p_.fy).asDiagonal() * d_distort * d_xy;
  return true;
}

// -------------------------------------------------------------------- MEI

MeiCamera::MeiCamera(const Params& params) : CameraModel(params.width, params.height), p_(params) {
  if (params.gamma1 <= 0 || params.gamma2 <= 0) throw std::invalid_argument("MeiCamera: gamma1 and gamma2 must be > 0");
  if (!(params.xi >= 0)) throw std::invalid_argument("MeiCamera: xi must be >= 0");
}

Eigen::Vector2d MeiCamera::distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian) const {
  return distortK1K2(xy, p_.k1, p_.k2, p_.p1, p_.p2, jacobian);
}

Eigen::Vector3d MeiCamera::lift(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d distorted((pixel.x() - p_.u0) / p_.gamma1, (pixel.y() - p_.v0) / p_.gamma2);
  Eigen::Vector2d m =
      undistortByNewton(distorted, [this](const Eigen::Vector2d& v, Eigen::Matrix2d* j) { return distort(v, j); });
  // Back onto the unit sphere: S = (l mx, l my, l - xi) with |S| = 1 gives
  // l = (xi + s) / (1 + r2), s = sqrt(1 + (1 - xi^2) r2); the + root is the
  // side of the sphere that projects (l = S_z + xi > 0).
  const double xi = p_.xi;
  double r2 = m.squaredNorm();
  double s = 1;  // xi = 1 (parabolic): every point of the plane has a preimage, s is 1
  if (xi != 1.0) {
    // xi > 1: the image is a disc of radius^2 1 / (xi^2 - 1); outside it, use its rim.
    if (xi > 1 && r2 * (xi * xi - 1) > 1) {
      m *= std::sqrt(1 / ((xi * xi - 1) * r2));
      r2 = m.squaredNorm();
    }
    s = std::sqrt(std::max(0.0, 1 + (1 - xi * xi) * r2));
  }
  const double lambda = (xi + s) / (1 + r2);
  // z = l - xi, expanded.
  return scaleRay({lambda * m.x(), lambda * m.y(), (s - xi * r2) / (1 + r2)});
}

bool MeiCamera::project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const {
  Eigen::Matrix<double, 2, 3> unused;
  return projectWithJacobian(point, pixel, &unused);
}

bool MeiCamera::projectWithJacobian(const Eigen::Vector3d& point, Eigen::Vector2d* pixel,
                                    Eigen::Matrix<double, 2, 3>* jacobian) const {
  const double norm = point.norm();
  if (norm < 1e-12) return false;
  const double xi = p_.xi;
  const double fold = xi <= 1 ? xi : 1 / xi;  // cos of the largest angle with a unique pixel is -fold
  if (point.z() / norm <= -fold + 1e-9) return false;
  const double denom = point.z() + xi * norm;
  const Eigen::Vector2d m = point.head<2>() / denom;
  Eigen::Matrix2d d_distort;
  const Eigen::Vector2d d = distort(m, &d_distort);
  *pixel = {p_.gamma1 * d.x() + p_.u0, p_.gamma2 * d.y() + p_.v0};
  const Eigen::RowVector3d d_denom = xi * point.transpose() / norm + Eigen::RowVector3d(0, 0, 1);
  Eigen::Matrix<double, 2, 3> d_m;
  d_m << 1, 0, 0, 0, 1, 0;
  d_m = (d_m - m * d_denom) / denom;
  *jacobian = Eigen::Vector2d(p_.gamma1, p_.gamma2).asDiagonal() * d_distort * d_m;
  return true;
}

// ---------------------------------------------------------------- YAML I/O

namespace {
// fx, fy, cx, cy of a PINHOLE or PINHOLE_FULL file.
template <typename Params>
void readPinholeProjection(YamlReader& yaml, Params* p) {
  p->fx = yaml.requireDouble("projection_parameters.fx", 1e-6, 1e9);
  p->fy = yaml.requireDouble("projection_parameters.fy", 1e-6, 1e9);
  p->cx = yaml.requireDouble("projection_parameters.cx");
  p->cy = yaml.requireDouble("projection_parameters.cy");
}
}  // namespace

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
    readPinholeProjection(yaml, &p);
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
  if (type == "PINHOLE_FULL") {
    PinholeFullCamera::Params p;
    p.width = width;
    p.height = height;
    p.k1 = yaml.requireDouble("distortion_parameters.k1");
    p.k2 = yaml.requireDouble("distortion_parameters.k2");
    p.k3 = yaml.requireDouble("distortion_parameters.k3");
    p.k4 = yaml.requireDouble("distortion_parameters.k4");
    p.k5 = yaml.requireDouble("distortion_parameters.k5");
    p.k6 = yaml.requireDouble("distortion_parameters.k6");
    p.p1 = yaml.requireDouble("distortion_parameters.p1");
    p.p2 = yaml.requireDouble("distortion_parameters.p2");
    readPinholeProjection(yaml, &p);
    return std::make_shared<PinholeFullCamera>(p);
  }
  if (type == "MEI") {
    MeiCamera::Params p;
    p.width = width;
    p.height = height;
    p.xi = yaml.requireDouble("mirror_parameters.xi", 0, 1e6);
    p.k1 = yaml.requireDouble("distortion_parameters.k1");
    p.k2 = yaml.requireDouble("distortion_parameters.k2");
    p.p1 = yaml.requireDouble("distortion_parameters.p1");
    p.p2 = yaml.requireDouble("distortion_parameters.p2");
    p.gamma1 = yaml.requireDouble("projection_parameters.gamma1", 1e-6, 1e9);
    p.gamma2 = yaml.requireDouble("projection_parameters.gamma2", 1e-6, 1e9);
    p.u0 = yaml.requireDouble("projection_parameters.u0");
    p.v0 = yaml.requireDouble("projection_parameters.v0");
    return std::make_shared<MeiCamera>(p);
  }
  yaml.fail("model_type",
            "unsupported camera model '" + type + "' (PINHOLE, PINHOLE_FULL, KANNALA_BRANDT or MEI)");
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
  } else if (const auto* full = dynamic_cast<const PinholeFullCamera*>(&model)) {
    const auto& p = full->params();
    out << "distortion_parameters:\n   k1: " << p.k1 << "\n   k2: " << p.k2 << "\n   k3: " << p.k3
        << "\n   k4: " << p.k4 << "\n   k5: " << p.k5 << "\n   k6: " << p.k6 << "\n   p1: " << p.p1
        << "\n   p2: " << p.p2 << "\n";
    out << "projection_parameters:\n   fx: " << p.fx << "\n   fy: " << p.fy << "\n   cx: " << p.cx
        << "\n   cy: " << p.cy << "\n";
  } else if (const auto* mei = dynamic_cast<const MeiCamera*>(&model)) {
    const auto& p = mei->params();
    out << "mirror_parameters:\n   xi: " << p.xi << "\n";
    out << "distortion_parameters:\n   k1: " << p.k1 << "\n   k2: " << p.k2 << "\n   p1: " << p.p1
        << "\n   p2: " << p.p2 << "\n";
    out << "projection_parameters:\n   gamma1: " << p.gamma1 << "\n   gamma2: " << p.gamma2
        << "\n   u0: " << p.u0 << "\n   v0: " << p.v0 << "\n";
  } else {
    throw std::runtime_error(calib_path + ": cannot write camera model " + model.typeName());
  }
  if (!out) throw std::runtime_error(calib_path + ": write failed");
}

}  // namespace e2vins
