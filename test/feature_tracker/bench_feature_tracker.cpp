// Per-frame cost of the feature tracker at the VIODE size: 752x480, 150
// features, a texture panning by a few pixels per frame so that tracks are
// lost and re-seeded as in a real sequence.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <vector>

#include "e2vins/feature_tracker/feature_tracker.h"
#include "tracker_test_util.h"

int main() {
  using e2vins::test::makeTexture;
  const int width = 752, height = 480, frames = 200;
  e2vins::Config config = e2vins::test::makeTrackerConfig(width, height);
  config.max_cnt = 150;
  config.min_dist = 30;
  config.show_track = false;

  // Pre-render the frames so only tracking is timed.
  const cv::Mat world = makeTexture(width + 400, height + 200, 42);
  std::vector<cv::Mat> images;
  for (int k = 0; k < frames; ++k) {
    const double phase = 2.0 * CV_PI * k / frames;
    const double ox = 200.0 + 180.0 * std::sin(phase), oy = 100.0 + 80.0 * std::sin(2.0 * phase);
    cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -ox, 0, 1, -oy);
    cv::Mat view;
    cv::warpAffine(world, view, m, cv::Size(width, height), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    images.push_back(e2vins::test::to8u(view));
  }

  const int default_threads = cv::getNumThreads();
  // freq 0 publishes (and so seeds) every frame; freq 10 at 20 Hz seeds on
  // every second frame only.
  struct Run { int threads; bool show_track; double freq; };
  for (const Run run : {Run{default_threads, false, 0.0}, Run{default_threads, true, 0.0},
                        Run{1, false, 0.0}, Run{default_threads, false, 10.0}}) {
    cv::setNumThreads(run.threads);
    config.show_track = run.show_track;
    config.freq = run.freq;
    const bool show_track = run.show_track;
    e2vins::FeatureTracker tracker(config, 0);
    std::vector<double> ms;
    size_t features = 0;
    // Process CPU time too: on a shared machine wall time includes waiting.
    const std::clock_t cpu_start = std::clock();
    for (int k = 0; k < frames; ++k) {
      const auto start = std::chrono::steady_clock::now();
      features += tracker.track(0.05 * k, images[k]).features.size();
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    }
    const double cpu_ms = 1000.0 * (std::clock() - cpu_start) / CLOCKS_PER_SEC / frames;
    std::vector<double> steady(ms.begin() + 1, ms.end());  // the first frame only seeds
    std::sort(steady.begin(), steady.end());
    double mean = 0.0;
    for (double v : steady) mean += v;
    mean /= steady.size();
    std::printf("bench_feature_tracker: %dx%d max_cnt %d show_track %d opencv_threads %d freq %g: mean %.2f ms/frame, median %.2f, p95 %.2f, "
                "cpu %.2f ms/frame, %.1f features/frame\n",
                width, height, config.max_cnt, show_track, run.threads, run.freq, mean, steady[steady.size() / 2],
                steady[steady.size() * 95 / 100], cpu_ms, static_cast<double>(features) / frames);
  }
  return 0;
}
