// Throughput of motion compensation plus accumulation on one core, for the
// two sensor layouts (346x260 DAVIS-like with distortion, 752x480 VIODE-like
// pinhole): synthetic events under rotation and translation, one window
// after another. The pre-issue-25 loop (reference_accumulation.h) runs on the
// same events back to back, so the before/after ratio comes from one run on
// the same machine load; the two outputs must also match bit for bit.
#include <time.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "e2vins/event_frontend/gyro_history.h"
#include "e2vins/event_frontend/motion_compensation.h"
#include "reference_accumulation.h"
#include "synthetic_events.h"

namespace {

using namespace e2vins;

// CPU time of this thread: the figure for one core even on a busy machine.
double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool sameBits(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

struct LayoutResult {
  double mev_per_s = 0.0, reference_mev_per_s = 0.0;
  bool identical = false;
};

LayoutResult benchLayout(const std::string& name, std::shared_ptr<const PinholeCamera> cam, int dots_count) {
  const Eigen::Matrix4d body_T_cam = test::viodeBodyTCam();
  test::SceneSpec spec;
  spec.t_end = 1.0;
  spec.events_per_pixel = 6.0;
  spec.noise_rate = 1e5;
  const auto dots = test::randomDots(dots_count, 0, 0, cam->width(), cam->height(), Eigen::Vector2d::Zero(), 1);
  const std::vector<Event> events = test::renderEvents(*cam, body_T_cam.topLeftCorner<3, 3>(), spec, dots, 2);
  const EventSpan span{events.data(), events.size()};

  GyroHistory gyro;
  for (const ImuSample& s : test::gyroSamples(spec, 0.9, 200.0, Eigen::Vector3d::Zero())) gyro.add(s);
  const MotionCompensator compensator(cam);
  const test::ReferenceAccumulator reference(*cam);
  const double t0 = spec.t_end - spec.window;
  const Eigen::Vector3d velocity(0, 0, 5);
  // About 1e8 events per variant whatever the layout.
  const int repeats = std::max(5, static_cast<int>(1e8 / std::max<size_t>(1, events.size())));
  cv::Mat count, tsum, ref_count, ref_tsum;
  size_t landed = 0, ref_landed = 0;
  double cpu = 0.0, ref_cpu = 0.0;
  for (int k = 0; k < repeats; ++k) {
    // Per window: bin rotations from the gyro, then the per-event loop;
    // the two variants alternate so both see the same machine load.
    double start = threadCpuSeconds();
    std::vector<Eigen::Matrix3d> R;
    gyro.rotationsToEnd(t0, spec.t_end, 60, Eigen::Vector3d::Zero(), &R);
    const auto bins = cameraMotionBins(R, body_T_cam, &velocity, t0, spec.t_end);
    landed = compensator.accumulate(span, t0, spec.t_end, bins, cv::Mat(), 0.1f, &count, &tsum);
    const double mid = threadCpuSeconds();
    ref_landed = reference.accumulate(span, t0, spec.t_end, bins, cv::Mat(), 0.1f, &ref_count, &ref_tsum);
    const double end = threadCpuSeconds();
    cpu += mid - start;
    ref_cpu += end - mid;
  }
  LayoutResult r;
  const double mev = repeats * static_cast<double>(events.size()) / 1e6;
  r.mev_per_s = mev / cpu;
  r.reference_mev_per_s = mev / ref_cpu;
  r.identical = landed == ref_landed && sameBits(count, ref_count) && sameBits(tsum, ref_tsum);
  std::printf("%s: %zu events per window, %d windows: %.1f Mev/s per core, before %.1f Mev/s, ratio %.2f, %s\n",
              name.c_str(), events.size(), repeats, r.mev_per_s, r.reference_mev_per_s,
              r.mev_per_s / r.reference_mev_per_s, r.identical ? "outputs identical" : "OUTPUTS DIFFER");
  return r;
}

}  // namespace

int main() {
  const LayoutResult ecmd = benchLayout(
      "346x260", test::makePinhole({346, 260, 255.0, 254.0, 172.0, 131.0, -0.25, 0.08, 1e-3, -5e-4}), 4000);
  const LayoutResult viode =
      benchLayout("752x480", test::makePinhole({752, 480, 376.0, 376.0, 376.0, 240.0, 0.0, 0.0, 0.0, 0.0}), 16000);
  // The summary line: the issue-25 figure (target >= 100 Mev/s per core).
  std::printf("event_frontend: %.1f Mev/s per core at 346x260 (before %.1f, ratio %.2f), %.1f at 752x480 "
              "(before %.1f, ratio %.2f)\n",
              ecmd.mev_per_s, ecmd.reference_mev_per_s, ecmd.mev_per_s / ecmd.reference_mev_per_s,
              viode.mev_per_s, viode.reference_mev_per_s, viode.mev_per_s / viode.reference_mev_per_s);
  return ecmd.identical && viode.identical ? 0 : 1;
}
