#include "track_oracle_run.h"


#include "e2vins/common/config.h"
#include "e2vins/system/pipeline.h"
#include "e2vins/system/pipeline_outputs.h"
#include "e2vins/feature_tracker/feature_tracker.h"
#include "e2vins/feature_tracker/grayscale.h"
#include "e2vins/sim/outputs.h"
#include "e2vins/sim/sequence.h"
#include "oracle_tracks.h"

namespace e2vins {
namespace sim {
namespace {

class OracleSink : public SequenceSink {
 public:
  OracleSink(const SequenceGenerator& gen, const Config& config, OutputFiles* files, Pipeline* pipeline,
             OracleTracks* oracle, TrackOracleResult* result)
      : gen_(gen), start_(static_cast<double>(gen.options().start_time)), files_(files), pipeline_(pipeline),
        tracker_(config, 0), oracle_(oracle), result_(result) {}
  double first_t = 0.0;  // sequence time of the first IMU sample and frame given

  void onImu(const ImuSample& sample, const BodyState& truth, const Eigen::Vector3d& acc_bias,
             const Eigen::Vector3d& gyr_bias) override {
    files_->writeImu(truth, acc_bias, gyr_bias);
    if (sample.t < first_t) return;
    ImuSample stamped = sample;
    stamped.t += start_;
    pipeline_->addImu(stamped);
  }
  void onEvents(double, const std::vector<Event>&) override {}
  void onFrame(double t, const cv::Mat& image, const cv::Mat&, const RenderOutput& rendered) override {
    if (t < first_t) return;
    FeatureFrame frame = tracker_.track(start_ + t, toGrayscale("bgr8", image));
    // Every tracked frame, so that the truth velocities span one frame.
    if (oracle_) oracle_->apply(gen_.trajectory().at(t), rendered, &frame);
    if (!tracker_.publishThisFrame()) return;
    record(pipeline_->processFeatures(std::move(frame), nullptr));
    ++result_->frames;
  }
  void record(const FrameReport& report) {
    if (!report.pose_valid) return;
    result_->estimated.push_back(report.pose.p);
    result_->truth.push_back(gen_.trajectory().at(report.t - start_).p);
  }

 private:
  const SequenceGenerator& gen_;
  double start_;
  OutputFiles* files_;
  Pipeline* pipeline_;
  FeatureTracker tracker_;
  OracleTracks* oracle_;
  TrackOracleResult* result_;
};

}  // namespace

TrackOracleResult runTrackOracle(SimOptions sim, const TrackOracleOptions& options,
                                 const std::function<void(double)>& progress) {
  sim.events = false;
  sim.stereo = false;
  SequenceGenerator gen(sim);
  OutputFiles files(sim.out_dir, sim.start_time);
  writeConfigFiles(sim.out_dir, gen);
  Config config = loadConfig(sim.out_dir + "/config/e2vins.yaml");
  config.dynamicity_mode = DynamicityMode::kOff;
  RunOutputs outputs(sim.out_dir);
  PipelineOptions pipeline_options;
  pipeline_options.deterministic = true;
  pipeline_options.run_front_ends = false;
  Pipeline pipeline(config, &outputs, pipeline_options);
  OracleTracks oracle(*gen.camera(), gen.layout().body_T_cam, options.pixel_noise, options.noise_seed);
  TrackOracleResult result;
  OracleSink sink(gen, config, &files, &pipeline, options.truth_tracks ? &oracle : nullptr, &result);
  sink.first_t = options.start_s;
  gen.run(&sink, progress);
  for (const FrameReport& report : pipeline.finish()) sink.record(report);
  files.close();
  result.initialized = pipeline.stats().initialized;
  result.resets = pipeline.stats().resets;
  result.observations_dropped = oracle.featuresDropped();
  return result;
}

}  // namespace sim
}  // namespace e2vins
