// Throughput of motion compensation plus accumulation on one core at
// 346x260: synthetic events under rotation, one window after another.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <vector>

#include "e2vins/event_frontend/gyro_history.h"
#include "e2vins/event_frontend/motion_compensation.h"
#include "synthetic_events.h"

int main() {
  using namespace e2vins;
  const auto cam = test::davisCamera();
  const Eigen::Matrix4d body_T_cam = test::viodeBodyTCam();
  test::SceneSpec spec;
  spec.t_end = 1.0;
  spec.events_per_pixel = 6.0;
  spec.noise_rate = 1e5;
  const auto dots = test::randomDots(4000, 0, 0, 346, 260, Eigen::Vector2d::Zero(), 1);
  const std::vector<Event> events =
      test::renderEvents(*cam, body_T_cam.topLeftCorner<3, 3>(), spec, dots, 2);

  GyroHistory gyro;
  for (const ImuSample& s : test::gyroSamples(spec, 0.9, 200.0, Eigen::Vector3d::Zero())) gyro.add(s);
  MotionCompensator compensator(cam);
  const double t0 = spec.t_end - spec.window;
  const Eigen::Vector3d velocity(0, 0, 5);
  cv::Mat count, tsum;
  size_t total = 0;
  const int repeats = 200;
  // CPU time of this thread: the figure for one core even on a busy machine.
  auto cpu_now = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  };
  const double cpu_start = cpu_now();
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < repeats; ++k) {
    // Per window: bin rotations from the gyro, then the per-event loop.
    std::vector<Eigen::Matrix3d> R;
    gyro.rotationsToEnd(t0, spec.t_end, 60, Eigen::Vector3d::Zero(), &R);
    const auto bins = cameraMotionBins(R, body_T_cam, &velocity, t0, spec.t_end);
    total += compensator.accumulate(EventSpan{events.data(), events.size()}, t0, spec.t_end, bins,
                                    cv::Mat(), 0.1f, &count, &tsum);
  }
  const double cpu = cpu_now() - cpu_start;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double mev = repeats * static_cast<double>(events.size()) / 1e6;
  std::printf("events per window: %zu, windows: %d, cpu %.3f s, wall %.3f s (%.1f Mev/s wall)\n",
              events.size(), repeats, cpu, wall, mev / wall);
  std::printf("event_frontend: %.1f Mev/s\n", mev / cpu);
  return total > 0 ? 0 : 1;
}
