// Throughput of the frames-to-events converter on one core: VIODE-size
// (752x480) simulated frames at 20 Hz of a forward-driving street with
// moving cars, converted with each interpolation. In-line use with rosbag
// play needs a real-time factor above 1 (CPU time per frame below 50 ms).
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <ctime>
#include <string>
#include <vector>

#include "e2vins/event_frontend/frames_to_events.h"
#include "e2vins/sim/options.h"
#include "e2vins/sim/sequence.h"

namespace {

using namespace e2vins;

// CPU time of the whole process: OpenCV may spread the flow over threads.
double processCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// Keeps only the frames.
class FrameCollector : public sim::SequenceSink {
 public:
  void onImu(const ImuSample&, const sim::BodyState&, const Eigen::Vector3d&, const Eigen::Vector3d&) override {}
  void onFrame(double t, const cv::Mat& image, const cv::Mat&, const sim::RenderOutput&) override {
    times.push_back(t);
    frames.push_back(image.clone());
  }
  void onEvents(double, const std::vector<Event>&) override {}
  std::vector<double> times;
  std::vector<cv::Mat> frames;
};

void run(const FrameCollector& input, FrameInterpolation interpolation, const char* name,
         const EventSynthesisConfig& config, int substeps, double flow_step) {
  const cv::Mat& first = input.frames.front();
  FramesToEvents converter(first.cols, first.rows, config, substeps, true, interpolation);
  converter.setFlowStep(flow_step);
  std::vector<Event> events;
  std::string error;
  size_t total_events = 0;
  double substep_sum = 0.0;
  const double start = processCpuSeconds();
  for (size_t k = 0; k < input.frames.size(); ++k) {
    events.clear();
    if (!converter.addFrame(input.frames[k], input.times[k], &events, &error)) {
      std::fprintf(stderr, "bench_frames_to_events: %s\n", error.c_str());
      return;
    }
    total_events += events.size();
    substep_sum += converter.lastMeanSubsteps();
  }
  const double cpu = processCpuSeconds() - start;
  const size_t intervals = input.frames.size() - 1;
  const double ms_per_frame = 1e3 * cpu / input.frames.size();
  const double frame_dt = (input.times.back() - input.times.front()) / intervals;
  std::printf("frames_to_events %-6s %dx%d: %.1f ms CPU per frame, real-time factor %.2f at %.0f Hz, "
              "%.1f sub-samples per interval (pixel mean), %.2f Mev/s of output\n",
              name, first.cols, first.rows, ms_per_frame, 1e3 * frame_dt / ms_per_frame, 1.0 / frame_dt,
              substep_sum / intervals, total_events / (input.times.back() - input.times.front()) / 1e6);
}

}  // namespace

// Optional arguments: the sub-sample floor and the flow step (px), for tuning.
int main(int argc, char** argv) {
  const int substeps = argc > 1 ? std::atoi(argv[1]) : FramesToEvents::kDefaultSubsteps;
  const double flow_step = argc > 2 ? std::atof(argv[2]) : FramesToEvents::kDefaultFlowStep;
  if (substeps < 1 || substeps > FramesToEvents::kMaxSubsteps || !(flow_step > 0.0)) {
    std::fprintf(stderr, "usage: bench_frames_to_events [substeps in [1, %d] [flow step px > 0]]\n",
                 FramesToEvents::kMaxSubsteps);
    return 2;
  }
  // As e2vins_sim would: the VIODE layout's own event thresholds.
  const char* sim_argv[] = {"bench", "--layout", "viode", "--level", "high", "--seed", "1", "--duration", "2",
                        "--out", "/nonexistent", "--no-events", "--threads", "2"};
  sim::SimOptions options;
  bool help = false;
  std::string error;
  if (!sim::parseSimOptions(static_cast<int>(std::size(sim_argv)), sim_argv, &options, &help, &error)) {
    std::fprintf(stderr, "bench_frames_to_events: %s\n", error.c_str());
    return 1;
  }
  sim::SequenceGenerator generator(options);
  FrameCollector input;
  generator.run(&input);
  if (input.frames.size() < 2) {
    std::fprintf(stderr, "bench_frames_to_events: the simulator gave %zu frames\n", input.frames.size());
    return 1;
  }
  const EventSynthesisConfig& config = options.events_config;
  run(input, FrameInterpolation::kLinear, "linear", config, substeps, flow_step);
  run(input, FrameInterpolation::kFlow, "flow", config, substeps, flow_step);
  return 0;
}
