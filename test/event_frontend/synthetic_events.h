// Synthetic event scenes for the event front-end tests and benchmark: scene
// dots described in the (compensated) pixel grid of the frame time t_k, each
// emitting events at a rate proportional to its image speed while the camera
// rotates at a constant rate. Dots with a velocity move on their own.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "test_cameras.h"
#include "e2vins/common/camera_model.h"
#include "e2vins/common/types.h"

namespace e2vins {
namespace test {

// DAVIS346-like pinhole with mild radial-tangential distortion.
inline std::shared_ptr<const CameraModel> davisCamera() {
  return makePinhole({346, 260, 255.0, 254.0, 172.0, 131.0, -0.25, 0.08, 1e-3, -5e-4});
}

// body_T_cam with VIODE's rotation [[0,0,1],[1,0,0],[0,1,0]] and a small lever arm.
inline Eigen::Matrix4d viodeBodyTCam() {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  T.topRightCorner<3, 1>() << 0.05, -0.02, 0.01;
  return T;
}

struct SceneDot {
  Eigen::Vector2d pixel;                                  // at t_k, compensated grid
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();     // px/s of its own motion
};

struct SceneSpec {
  double t_end = 1.0;
  double window = 0.03;
  Eigen::Vector3d body_rate = Eigen::Vector3d(0.4, -0.9, 0.3);  // rad/s
  double events_per_pixel = 0.8;  // events per pixel of image travel
  double noise_rate = 0.0;        // uniform noise events per second over the sensor
};

inline Eigen::Matrix3d expSO3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  return a < 1e-12 ? Eigen::Matrix3d::Identity()
                   : Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// Pixel where a dot is seen at time t (false when it leaves the image).
inline bool observe(const CameraModel& cam, const Eigen::Matrix3d& R_bc, const SceneSpec& s,
                    const SceneDot& dot, double t, Eigen::Vector2d* px) {
  const Eigen::Vector2d q = dot.pixel + dot.velocity * (t - s.t_end);
  const Eigen::Vector3d f_k = cam.lift(q);
  const Eigen::Vector3d w_c = R_bc.transpose() * s.body_rate;
  const Eigen::Vector3d f_t = expSO3(w_c * (s.t_end - t)) * f_k;
  return cam.project(f_t, px) && px->x() > -0.5 && px->y() > -0.5 &&
         px->x() < cam.width() - 0.5 && px->y() < cam.height() - 0.5;
}

// Events of the dots over (t_end - window, t_end], time sorted.
inline std::vector<Event> renderEvents(const CameraModel& cam, const Eigen::Matrix3d& R_bc,
                                       const SceneSpec& s, const std::vector<SceneDot>& dots,
                                       unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<Event> events;
  const double t0 = s.t_end - s.window;
  for (const SceneDot& dot : dots) {
    Eigen::Vector2d a, b;
    if (!observe(cam, R_bc, s, dot, t0, &a) || !observe(cam, R_bc, s, dot, s.t_end, &b)) continue;
    const double travel = (b - a).norm();
    std::poisson_distribution<int> count(std::max(1e-6, travel * s.events_per_pixel));
    const int n = count(rng);
    for (int i = 0; i < n; ++i) {
      const double t = t0 + s.window * (1.0 - uni(rng));  // (t0, t_end]
      Eigen::Vector2d px;
      if (!observe(cam, R_bc, s, dot, t, &px)) continue;
      Event e;
      e.t = t;
      e.x = static_cast<uint16_t>(std::lround(px.x()));
      e.y = static_cast<uint16_t>(std::lround(px.y()));
      e.polarity = uni(rng) < 0.5;
      events.push_back(e);
    }
  }
  std::poisson_distribution<int> noise(s.noise_rate * s.window);
  const int n_noise = noise(rng);
  for (int i = 0; i < n_noise; ++i) {
    Event e;
    e.t = t0 + s.window * (1.0 - uni(rng));
    e.x = static_cast<uint16_t>(uni(rng) * cam.width()) % cam.width();
    e.y = static_cast<uint16_t>(uni(rng) * cam.height()) % cam.height();
    events.push_back(e);
  }
  std::sort(events.begin(), events.end(), [](const Event& l, const Event& r) { return l.t < r.t; });
  return events;
}

// Gyro samples at rate_hz covering [t_begin, t_end], measuring body_rate + bias.
inline std::vector<ImuSample> gyroSamples(const SceneSpec& s, double t_begin, double rate_hz,
                                          const Eigen::Vector3d& bias) {
  std::vector<ImuSample> out;
  for (double t = t_begin; t <= s.t_end + 0.01; t += 1.0 / rate_hz) {
    ImuSample imu;
    imu.t = t;
    imu.gyr = s.body_rate + bias;
    imu.acc = Eigen::Vector3d(0, 0, 9.81);
    out.push_back(imu);
  }
  return out;
}

inline std::vector<SceneDot> randomDots(int n, double x0, double y0, double x1, double y1,
                                        const Eigen::Vector2d& velocity, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1);
  std::vector<SceneDot> dots(n);
  for (SceneDot& d : dots) {
    d.pixel = Eigen::Vector2d(ux(rng), uy(rng));
    d.velocity = velocity;
  }
  return dots;
}

}  // namespace test
}  // namespace e2vins
