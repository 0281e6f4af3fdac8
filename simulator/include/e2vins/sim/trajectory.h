// Smooth analytic body trajectories: position and Euler angles are sums of
// sines, so velocity, acceleration and angular rate are exact (no finite
// differences), which lets the IMU be synthesized without discretization error.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace e2vins {
namespace sim {

// kHandheld: a walking person's camera (handheld_motion.h).
enum class MotionKind { kStreet, kRotation, kHandheld };

// Full kinematic state of the body (IMU) frame in the world frame (z up).
struct BodyState {
  double t = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();      // world frame
  Eigen::Vector3d a = Eigen::Vector3d::Zero();      // world frame, kinematic
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // world <- body
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  // body frame angular rate
};

// f(t) = sum_k A_k sin(w_k t + phi_k) with exact derivatives.
struct SineSum {
  std::array<double, 2> amp{}, freq{}, phase{};
  double value(double t) const;
  double rate(double t) const;
  double accel(double t) const;
};

// A standstill inserted into a trajectory by slowing its clock: the body is
// where the base trajectory is at tau(t), with d tau / dt easing from 1 to 0
// over `ramp` s up to t_stop (a cosine, so acceleration stays continuous),
// 0 for `wait` s, and back to 1 over `ramp` s. Velocity, acceleration and
// angular rate follow by the chain rule, so the IMU stays exact through it.
struct TimeWarp {
  double t_stop = 0.0;
  double wait = 0.0;  // 0: no standstill
  double ramp = 2.0;
  bool active() const { return wait > 0.0; }
  double tau(double t) const;
  double rate(double t) const;     // d tau / dt
  double rateDot(double t) const;  // d^2 tau / dt^2
  double resumeTime() const { return t_stop + wait; }  // the camera starts moving again
  double windowStart() const { return t_stop - ramp; }   // braking begins
  double windowEnd() const { return resumeTime() + ramp; }  // cruising again
};

// A clock held back by several standstills: active TimeWarps sorted by
// t_stop with disjoint windows [windowStart(), windowEnd()]. At t it is the
// warp of the last stop whose window has begun, less the wait + ramp that
// each earlier stop held it back. Evaluating that one warp, not a sum over
// the stops (as the handheld's StopSchedule does), keeps a lone stop exactly
// its TimeWarp: one-stop sequences stay bit-identical. No stops: the true clock.
struct WarpedClock {
  std::vector<TimeWarp> stops;
  double tau(double t) const;
  double rate(double t) const;     // d tau / dt
  double rateDot(double t) const;  // d^2 tau / dt^2
  bool stoppedAt(double t) const;  // inside some stop's wait

 private:
  // The last stop whose window begins at or before t, or -1 before the first.
  int current(double t) const;
};

class HandheldMotion;
struct WalkParams;

class Trajectory {
 public:
  // body_nominal: world <- body attitude when all Euler angles are zero
  // (e.g. a z-down body frame for the VIODE layout). The seed varies phases.
  // stops: standstills in time order (inactive ones are ignored); throws
  // std::invalid_argument when their windows overlap.
  Trajectory(MotionKind kind, const Eigen::Matrix3d& body_nominal, uint64_t seed,
             const std::vector<TimeWarp>& stops = {});
  // The handheld walk (kind kHandheld); its pauses are part of the walk, stops() stays empty.
  Trajectory(const WalkParams& walk, const Eigen::Matrix3d& body_nominal);

  BodyState at(double t) const;
  MotionKind kind() const { return kind_; }
  const std::vector<TimeWarp>& stops() const { return clock_.stops; }
  // The warped clock the base motion runs on (the true clock without stops).
  const WarpedClock& clock() const { return clock_; }
  // Mean forward speed along the street (0 for the rotation motion): the
  // body's x sways about meanSpeed() * clock().tau(t).
  double meanSpeed() const { return mean_speed_; }
  // The walk of a kHandheld trajectory, null otherwise.
  const HandheldMotion* handheld() const { return handheld_.get(); }

 private:
  BodyState unwarped(double t) const;

  MotionKind kind_;
  Eigen::Matrix3d body_nominal_;
  WarpedClock clock_;
  double mean_speed_ = 0.0;
  double height_ = 1.5;
  SineSum x_, y_, z_, yaw_, pitch_, roll_;
  std::shared_ptr<const HandheldMotion> handheld_;
};

}  // namespace sim
}  // namespace e2vins
