#include "init_sim_run.h"

#include <cmath>
#include <filesystem>

#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include "e2vins/estimator/estimator.h"
#include "e2vins/feature_tracker/feature_tracker.h"
#include "e2vins/sim/outputs.h"

namespace e2vins {
namespace init_sim {
namespace {

namespace fs = std::filesystem;

struct MemorySink : sim::SequenceSink {
  Recording* out;
  explicit MemorySink(Recording* recording) : out(recording) {}
  void onImu(const ImuSample& s, const sim::BodyState& truth, const Eigen::Vector3d&,
             const Eigen::Vector3d&) override {
    out->imu.push_back(s);
    if (out->motion_start < 0.0 && truth.v.norm() > kMovingSpeed) out->motion_start = s.t;
  }
  void onFrame(double t, const cv::Mat& image, const cv::Mat&, const sim::RenderOutput&) override {
    cv::Mat gray;
    if (image.channels() == 3)
      cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    else
      gray = image.clone();
    out->frame_times.push_back(t);
    out->frames.push_back(gray);
  }
  void onEvents(double, const std::vector<Event>&) override {}
};

}  // namespace

Recording record(sim::SequenceGenerator* gen) {
  Recording recording;
  MemorySink sink(&recording);
  gen->run(&sink);
  return recording;
}

Config simConfig(const sim::SequenceGenerator& gen) {
  const sim::SimOptions& o = gen.options();
  const fs::path dir = fs::temp_directory_path() /
                       ("e2vins_init_sim_" + std::string(sim::toString(o.layout)) + std::to_string(o.seed) +
                        (o.imu_noise_free ? "_nf_" : "_") + std::to_string(::getpid()));
  fs::create_directories(dir / "config");
  sim::writeConfigFiles(dir.string(), gen);
  const Config config = loadConfig((dir / "config" / "e2vins.yaml").string());
  fs::remove_all(dir);
  return config;
}

InitOutcome runUntilInitialized(const Recording& recording, const Config& config) {
  FeatureTracker tracker(config, 0);
  EstimatorOptions options;
  options.deterministic = true;
  Estimator estimator(config, options);
  InitOutcome out;
  std::vector<FeatureFrame> published;
  size_t next_imu = 0;
  for (size_t f = 0; f < recording.frames.size(); ++f) {
    const double t = recording.frame_times[f];
    // IMU slightly past the frame so the boundary sample can be interpolated.
    while (next_imu < recording.imu.size() && recording.imu[next_imu].t <= t + config.td + 0.011)
      estimator.addImu(recording.imu[next_imu++]);
    const FeatureFrame frame = tracker.track(t, recording.frames[f]);
    if (!tracker.publishThisFrame()) continue;
    published.push_back(frame);
    // The window before this frame: its times plus this frame's are what
    // the initializer aligns if it succeeds now (the slide after the first
    // solve drops one of them from windowPoses()).
    const std::vector<TimedPose> before = estimator.windowPoses();
    const EstimatorResult r = estimator.processFrame(frame);
    if (!r.reset_reason.empty()) out.resets.push_back("t = " + std::to_string(t) + ": " + r.reset_reason);
    if (!r.init_message.empty()) out.last_init_message = r.init_message;
    if (!r.pose_valid) continue;
    out.initialized = true;
    out.init_time = t;
    for (const TimedPose& p : before)
      for (const FeatureFrame& candidate : published)
        if (std::abs(candidate.t - p.t) < 1e-6) out.aligned_frames.push_back(candidate);
    out.aligned_frames.push_back(frame);
    out.window = estimator.windowPoses();
    return out;
  }
  return out;
}

}  // namespace init_sim
}  // namespace e2vins
