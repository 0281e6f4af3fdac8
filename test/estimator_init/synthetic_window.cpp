#include "synthetic_window.h"

#include <cmath>
#include <random>

namespace e2vins::test {
namespace {

// value, first and second derivative of a * sin(w t + phi)
struct Sine {
  double a, w, phi;
  double f(double t) const { return a * std::sin(w * t + phi); }
  double d(double t) const { return a * w * std::cos(w * t + phi); }
  double dd(double t) const { return -a * w * w * std::sin(w * t + phi); }
};

constexpr double kTwoPi = 2.0 * M_PI;

}  // namespace

TruthState truthAt(double t, const WindowSpec& spec) {
  // Handheld-like: a forward drift with swaying in all axes.
  const Sine px{0.4, kTwoPi * 0.9, 0.3}, py{0.3, kTwoPi * 1.1, 1.0}, pz{0.15, kTwoPi * 1.3, 0.5};
  const double drift = spec.translate ? 0.5 : 0.0;
  const double k = spec.translate && spec.sway ? 1.0 : 0.0;
  TruthState s;
  s.p = Eigen::Vector3d(drift * t + k * px.f(t), k * py.f(t), k * pz.f(t));
  s.v = Eigen::Vector3d(drift + k * px.d(t), k * py.d(t), k * pz.d(t));
  s.a = Eigen::Vector3d(k * px.dd(t), k * py.dd(t), k * pz.dd(t));

  const double amp = spec.rotation_amplitude;
  const Sine roll{0.1 * amp, kTwoPi * 0.8, 0.2}, pitch{0.08 * amp, kTwoPi * 1.0, 1.2},
      yaw{0.12 * amp, kTwoPi * 0.6, 0.7};
  const double r = roll.f(t), p = pitch.f(t), y = 0.3 + yaw.f(t);
  const Eigen::Matrix3d Rx = Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d Ry = Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.R = Rz * Ry * Rx;
  // R^T dR/dt for R = Rz Ry Rx, as a body-frame vector.
  s.omega = roll.d(t) * Eigen::Vector3d::UnitX() + pitch.d(t) * Rx.transpose() * Eigen::Vector3d::UnitY() +
            yaw.d(t) * (Ry * Rx).transpose() * Eigen::Vector3d::UnitZ();
  return s;
}

SyntheticWindow makeWindow(const WindowSpec& spec) {
  SyntheticWindow window;
  // Camera looks along body x (VIODE-like mounting), small lever arm.
  window.R_bc << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  window.t_bc = Eigen::Vector3d(0.05, 0.02, -0.01);
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> ux(-0.8, 0.8), uy(-0.6, 0.6), depth(3.0, 8.0);
  std::normal_distribution<double> noise(0.0, spec.pixel_noise / 460.0);

  const double dt_frame = 1.0 / spec.frame_rate;
  const double dt_imu = dt_frame / spec.imu_per_frame;
  const TruthState mid = truthAt(0.5 * (spec.num_frames - 1) * dt_frame, spec);
  const Eigen::Matrix3d R_wc_mid = mid.R * window.R_bc;
  const Eigen::Vector3d p_wc_mid = mid.p + mid.R * window.t_bc;
  for (int i = 0; i < spec.num_landmarks; ++i)
    window.landmarks.push_back(R_wc_mid * (depth(rng) * Eigen::Vector3d(ux(rng), uy(rng), 1.0)) +
                               p_wc_mid);

  auto imuAt = [&](int index) {
    const double t = index * dt_imu;
    const TruthState s = truthAt(t, spec);
    ImuSample sample;
    sample.t = t;
    sample.acc = s.R.transpose() * (s.a + window.gravity);
    sample.gyr = s.omega + spec.gyro_bias;
    if (spec.acc_noise > 0 || spec.gyr_noise > 0) {
      // Seeded by the sample index: a boundary sample is the same in both intervals.
      std::mt19937 imu_rng(spec.seed * 7919u + static_cast<unsigned>(index) * 104729u + 1u);
      std::normal_distribution<double> unit(0.0, 1.0);
      for (int i = 0; i < 3; ++i) {
        sample.acc[i] += spec.acc_noise * unit(imu_rng);
        sample.gyr[i] += spec.gyr_noise * unit(imu_rng);
      }
    }
    return sample;
  };

  for (int k = 0; k < spec.num_frames; ++k) {
    const int imu_index = k * spec.imu_per_frame;
    InitFrame frame;
    frame.t = imu_index * dt_imu;
    const TruthState s = truthAt(frame.t, spec);
    window.truth.push_back(s);
    const Eigen::Matrix3d R_wc = s.R * window.R_bc;
    const Eigen::Vector3d p_wc = s.p + s.R * window.t_bc;
    for (int id = 0; id < spec.num_landmarks; ++id) {
      const Eigen::Vector3d landmark =
          window.landmarks[id] + (id < spec.num_dynamic ? Eigen::Vector3d(frame.t * spec.dynamic_velocity +
                                                                          0.5 * frame.t * frame.t *
                                                                              spec.dynamic_acceleration)
                                                        : Eigen::Vector3d::Zero());
      const Eigen::Vector3d pc = R_wc.transpose() * (landmark - p_wc);
      if (pc.z() < 0.2) continue;
      const Eigen::Vector2d x = pc.head<2>() / pc.z();
      if (std::abs(x.x()) > 1.0 || std::abs(x.y()) > 0.8) continue;
      frame.features[id] = x + Eigen::Vector2d(noise(rng), noise(rng));
    }
    if (k > 0) {
      const int first = imu_index - spec.imu_per_frame;
      frame.preintegration = std::make_shared<ImuPreintegration>(
          imuAt(first), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoise());
      for (int i = first + 1; i <= imu_index; ++i) frame.preintegration->push(imuAt(i));
    }
    window.frames.push_back(frame);
  }
  return window;
}

AlignedTruth alignTruth(const SyntheticWindow& window) {
  AlignedTruth aligned;
  const Eigen::Matrix3d& R0 = window.truth[0].R;
  const double yaw = std::atan2(R0(1, 0), R0(0, 0));
  aligned.R_aligned_from_world = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  aligned.origin = window.truth[0].p;
  for (const TruthState& s : window.truth) {
    aligned.R_wb.push_back(aligned.R_aligned_from_world * s.R);
    aligned.p_wb.push_back(aligned.R_aligned_from_world * (s.p - aligned.origin));
    aligned.v_wb.push_back(aligned.R_aligned_from_world * s.v);
  }
  return aligned;
}

double rotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI;
}

}  // namespace e2vins::test
