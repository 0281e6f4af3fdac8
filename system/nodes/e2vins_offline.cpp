// e2vins_offline: runs the whole chain on a bag without a roscore, as fast as
// the CPU allows, and writes trajectory_tum.txt, vio.csv (VINS-Fusion's
// layout), timing.csv, weights.csv and summary.json into --out.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <cv_bridge/cv_bridge.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <ros/serialization.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

#include "e2vins/common/config.h"
#include "e2vins/common/config_writer.h"
#include "e2vins/estimator/estimator.h"
#include "e2vins/system/pipeline.h"
#include "e2vins/event_frontend/event_codec.h"
#include "e2vins/event_frontend/event_text_reader.h"
#include "e2vins/feature_tracker/grayscale.h"
#include "imu_msg.h"

namespace {

const char* const kUsage =
    "usage: e2vins_offline [--config] C.yaml --bag B.bag --out DIR [options]\n"
    "       e2vins_offline [--config] C.yaml --print-config\n"
    "  the config as --config C.yaml or as the one plain argument (not both)\n"
    "  reads the config's imu_topic (not with imu: 0), image0_topic, event_topic (if set)\n"
    "  and, with num_of_cam 2 (stereo), image1_topic: cam1 images pair with cam0 ones by stamp\n"
    "  --mode off|residual|events   override dynamicity_mode of the config\n"
    "  --deterministic              bit-identical runs (one Ceres thread, no solver time limit)\n"
    "  --sequential                 estimator on the reading thread, not beside it (slower, same results)\n"
    "  --start S                    skip the first S seconds of the bag\n"
    "  --duration S                 process only S seconds\n"
    "  --events-txt FILE            events from a 't x y p' text file instead of the bag\n"
    "  --dump-dynamicity DIR        one 16-bit PNG of D per frame, <t ns>.png\n"
    "  --print-config               print the effective config (defaults included) as YAML and exit\n"
    "  --quiet                      no progress output\n"
    "  --verbose                    one line per solved frame to stderr (features, sum w, rounds, solve ms)\n";

struct Options {
  std::string config, bag, out, mode, events_txt, dump_dynamicity;
  bool deterministic = false, sequential = false, quiet = false, verbose = false, print_config = false;
  double start = 0.0, duration = -1.0;
};

[[noreturn]] void usageError(const std::string& message) {
  std::cerr << "e2vins_offline: " << message << "\n" << kUsage;
  std::exit(2);
}

double parseSeconds(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(value >= 0)) usageError(flag + " expects seconds >= 0, got '" + text + "'");
  return value;
}

// The same file named twice (also as another spelling of its path) is no conflict.
bool sameFile(const std::string& a, const std::string& b) {
  if (a == b) return true;
  std::error_code error;
  return std::filesystem::equivalent(a, b, error) && !error;
}

Options parseOptions(int argc, char** argv) {
  Options o;
  std::string positional;  // the config, VINS-Fusion style (`vins_node config.yaml`)
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      // A following option is a forgotten value, not a path named "--quiet".
      if (i + 1 >= argc || std::string(argv[i + 1]).rfind("--", 0) == 0) usageError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--config") o.config = value();
    else if (arg == "--bag") o.bag = value();
    else if (arg == "--out") o.out = value();
    else if (arg == "--mode") o.mode = value();
    else if (arg == "--events-txt") o.events_txt = value();
    else if (arg == "--dump-dynamicity") o.dump_dynamicity = value();
    else if (arg == "--start") o.start = parseSeconds(arg, value());
    else if (arg == "--duration") o.duration = parseSeconds(arg, value());
    else if (arg == "--deterministic") o.deterministic = true;
    else if (arg == "--sequential") o.sequential = true;
    else if (arg == "--quiet") o.quiet = true;
    else if (arg == "--verbose") o.verbose = true;
    else if (arg == "--print-config") o.print_config = true;
    else if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else if (!arg.empty() && arg[0] != '-') {
      if (!positional.empty())
        usageError("more than one config file argument: '" + positional + "' and '" + arg + "'");
      positional = arg;
    } else usageError("unknown argument '" + arg + "'");
  }
  if (!positional.empty()) {
    if (!o.config.empty() && !sameFile(o.config, positional))
      usageError("config file given twice: '" + positional + "' (argument) and --config '" + o.config +
                 "'; give one");
    o.config = positional;
  }
  if (o.config.empty()) usageError("a config file is required (C.yaml or --config C.yaml)");
  if (o.print_config) return o;
  if (o.bag.empty()) usageError("--bag is required");
  if (o.out.empty()) usageError("--out is required");
  return o;
}

// Decodes an image message to mono8. On a bad message: counts the drop
// as <kind>_truncated / <kind>_bad_encoding, logs it and returns false.
bool decodeImage(const sensor_msgs::ImageConstPtr& image, const std::string& kind, e2vins::Pipeline* pipeline,
                 size_t* log_lines, cv::Mat* gray) {
  // cv_bridge wraps the buffer without checking its length.
  if (static_cast<uint64_t>(image->step) * image->height > image->data.size() || image->step == 0) {
    pipeline->countDrop(kind + "_truncated");
    if ((*log_lines)++ < 20)
      std::cerr << "e2vins_offline: " << kind << " dropped: " << image->data.size() << " bytes, step "
                << image->step << " x height " << image->height << " needs more\n";
    return false;
  }
  try {
    // Our own check first: cv_bridge's message for an unknown encoding names no alternatives.
    if (!e2vins::isSupportedEncoding(image->encoding)) e2vins::toGrayscale(image->encoding, cv::Mat());
    const cv_bridge::CvImageConstPtr cv_image = cv_bridge::toCvShare(image);
    *gray = e2vins::toGrayscale(image->encoding, cv_image->image);
  } catch (const std::exception& e) {
    pipeline->countDrop(kind + "_bad_encoding");
    if ((*log_lines)++ < 20) std::cerr << "e2vins_offline: " << kind << " dropped: " << e.what() << "\n";
    return false;
  }
  return true;
}

// meta.json of a simulator sequence (beside the bag) names layout, level, seed.
void addSequenceMeta(const std::string& bag, e2vins::JsonObject* summary) {
  const auto slash = bag.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : bag.substr(0, slash);
  std::ifstream in(dir + "/meta.json");
  std::string name = dir.substr(dir.find_last_of('/') + 1);
  summary->set("sequence", name);
  if (!in) return;
  std::stringstream text;
  text << in.rdbuf();
  const std::string json = text.str();
  for (const char* key : {"layout", "level"}) {
    std::smatch match;
    if (std::regex_search(json, match, std::regex(std::string("\"") + key + "\"\\s*:\\s*\"([^\"]*)\"")))
      summary->set(key, match[1].str());
  }
  std::smatch match;
  if (std::regex_search(json, match, std::regex("\"seed\"\\s*:\\s*([0-9]+)")))
    summary->set("seed", static_cast<int64_t>(std::stoll(match[1].str())));
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// One line per frame: how much of the window the weights keep.
void logFrames(const std::vector<e2vins::FrameReport>& reports) {
  for (const e2vins::FrameReport& r : reports)
    if (r.pose_valid)
      std::fprintf(stderr, "[e2vins_offline] t %.3f features %zu, sum w %.1f, rounds %d, solve %.1f ms\n", r.t,
                   r.features, r.weight_sum, r.alternating_rounds, r.timing.solve_ms);
}

// One vio.csv row per solved frame, as VINS-Fusion writes them (trajectory_tum.txt
// gets the same poses from the pipeline).
void writeVio(const std::vector<e2vins::FrameReport>& reports, e2vins::RunOutputs* outputs) {
  for (const e2vins::FrameReport& r : reports)
    if (r.pose_valid) outputs->writeVio(std::llround(r.pose.t * 1e9), r.pose, r.velocity);
}

class Progress {
 public:
  Progress(bool quiet, double total) : quiet_(quiet), total_(total), start_(std::chrono::steady_clock::now()) {}
  void update(double done, const e2vins::PipelineStats& stats, bool force = false) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::seconds(2)) return;
    last_ = now;
    const double wall = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "[e2vins_offline] %7.1f / %.1f s (%3.0f%%)  frames %llu  %s  %.1fx real time\n", done,
                 total_, total_ > 0 ? 100.0 * done / total_ : 0.0,
                 static_cast<unsigned long long>(stats.frames_processed),
                 stats.initialized ? "initialized" : "initializing", wall > 0 ? done / wall : 0.0);
  }
  double wallSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  bool quiet_;
  double total_;
  std::chrono::steady_clock::time_point start_, last_{};
};

}  // namespace

int main(int argc, char** argv) {
  const Options options = parseOptions(argc, argv);
  e2vins::Config config;
  try {
    config = e2vins::loadConfig(options.config);
    if (!options.mode.empty()) {
      if (!e2vins::parseDynamicityMode(options.mode, &config.dynamicity_mode))
        usageError("--mode expects off, residual or events, got '" + options.mode + "'");
      e2vins::validateConfig(config);
    }
  } catch (const e2vins::ConfigError& e) {
    std::cerr << "e2vins_offline: " << e.what() << "\n";
    return 1;
  }
  for (const std::string& warning : config.warnings) std::cerr << "e2vins_offline: warning: " << warning << "\n";
  if (options.print_config) {
    std::cout << e2vins::configToYaml(config);
    return 0;
  }
  if (const std::string reason = e2vins::unsupportedConfigReason(config); !reason.empty()) {
    std::cerr << "e2vins_offline: " << reason << "\n";
    return 1;
  }
  // Events from a text file stand in for an event topic.
  if (!options.events_txt.empty() && config.event_topic.empty()) config.event_topic = "file:" + options.events_txt;

  rosbag::Bag bag;
  try {
    bag.open(options.bag, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    std::cerr << "e2vins_offline: " << options.bag << ": cannot open bag: " << e.what() << "\n";
    return 1;
  }

  std::unique_ptr<e2vins::RunOutputs> outputs;
  try {
    outputs = std::make_unique<e2vins::RunOutputs>(options.out, options.dump_dynamicity);
  } catch (const std::exception& e) {
    std::cerr << "e2vins_offline: " << e.what() << "\n";
    return 1;
  }
  e2vins::PipelineOptions pipeline_options;
  pipeline_options.deterministic = options.deterministic;
  pipeline_options.overlap_back_end = !options.sequential;
  e2vins::Pipeline pipeline(config, outputs.get(), pipeline_options);

  // Events from a text file are merged in by time as the bag advances.
  e2vins::EventTextReader text_events;
  std::vector<e2vins::Event> text_batch;
  size_t text_next = 0;
  if (!options.events_txt.empty()) {
    std::string error;
    if (!text_events.open(options.events_txt, &error)) {
      std::cerr << "e2vins_offline: " << error << "\n";
      return 1;
    }
  }
  const bool events_from_bag = options.events_txt.empty() && config.hasEvents();
  auto feedTextEventsUntil = [&](double t) {
    while (true) {
      if (text_next >= text_batch.size()) {
        text_batch.clear();
        text_next = 0;
        if (!text_events.readBatch(20000, &text_batch)) return;
      }
      std::vector<e2vins::Event> packet;
      while (text_next < text_batch.size() && text_batch[text_next].t <= t) packet.push_back(text_batch[text_next++]);
      if (!packet.empty()) pipeline.addEvents(packet);
      if (text_next < text_batch.size()) return;
    }
  };

  std::vector<std::string> topics = {config.image0_topic};
  if (config.use_imu) topics.push_back(config.imu_topic);
  if (events_from_bag) topics.push_back(config.event_topic);
  if (config.stereo()) topics.push_back(config.image1_topic);
  rosbag::View full(bag);
  if (full.size() == 0) {
    std::cerr << "e2vins_offline: " << options.bag << ": bag is empty\n";
    return 1;
  }
  const ros::Time bag_begin = full.getBeginTime(), bag_end = full.getEndTime();
  const ros::Time begin = bag_begin + ros::Duration(options.start);
  const ros::Time end = options.duration >= 0 ? std::min(bag_end, begin + ros::Duration(options.duration)) : bag_end;
  rosbag::View view(bag, rosbag::TopicQuery(topics), begin, end);
  {
    std::set<std::string> present;
    for (const rosbag::ConnectionInfo* c : view.getConnections()) present.insert(c->topic);
    for (const std::string& topic : topics)
      if (!present.count(topic))
        std::cerr << "e2vins_offline: warning: topic " << topic << " not in " << options.bag << "\n";
  }

  Progress progress(options.quiet, (end - begin).toSec());
  std::string event_type_error;
  std::vector<uint8_t> buffer;
  e2vins::EventPacket packet;
  e2vins::EventMessageDecoder event_decoder;
  size_t log_lines = 0;
  for (const rosbag::MessageInstance& m : view) {
    const std::string& topic = m.getTopic();
    if (config.use_imu && topic == config.imu_topic) {
      const auto imu = m.instantiate<sensor_msgs::Imu>();
      if (!imu) {
        pipeline.countDrop("imu_wrong_type");
        continue;
      }
      pipeline.addImu(e2vins::imuSampleFromMessage(*imu));
    } else if (topic == config.image0_topic) {
      const auto image = m.instantiate<sensor_msgs::Image>();
      if (!image) {
        pipeline.countDrop("image_wrong_type");
        continue;
      }
      const double t = image->header.stamp.toSec();
      if (!options.events_txt.empty()) feedTextEventsUntil(t);
      cv::Mat gray;
      if (!decodeImage(image, "image", &pipeline, &log_lines, &gray)) continue;
      const std::vector<e2vins::FrameReport> reports = pipeline.addImage(t, gray);
      writeVio(reports, outputs.get());
      if (options.verbose) logFrames(reports);
    } else if (config.stereo() && topic == config.image1_topic) {
      const auto image = m.instantiate<sensor_msgs::Image>();
      if (!image) {
        pipeline.countDrop("image1_wrong_type");
        continue;
      }
      cv::Mat gray;
      if (!decodeImage(image, "image1", &pipeline, &log_lines, &gray)) continue;
      const std::vector<e2vins::FrameReport> reports = pipeline.addRightImage(image->header.stamp.toSec(), gray);
      writeVio(reports, outputs.get());
      if (options.verbose) logFrames(reports);
    } else if (events_from_bag && topic == config.event_topic) {
      e2vins::EventMessageKind kind;
      if (!e2vins::recognizeEventArrayType(m.getDataType(), m.getMD5Sum(), &kind, &event_type_error)) {
        pipeline.countDrop("events_wrong_type");
        if (log_lines++ < 20) std::cerr << "e2vins_offline: " << event_type_error << "\n";
        continue;
      }
      buffer.resize(m.size());
      ros::serialization::OStream stream(buffer.data(), buffer.size());
      m.write(stream);
      std::string error;
      if (!event_decoder.decode(kind, buffer.data(), buffer.size(), &packet, &error)) {
        pipeline.countDrop("events_malformed_packet");
        if (log_lines++ < 20) std::cerr << "e2vins_offline: event packet dropped: " << error << "\n";
        continue;
      }
      pipeline.addEvents(packet.events);
    }
    for (const std::string& line : pipeline.takeLog())
      if (log_lines++ < 200) std::cerr << "e2vins_offline: " << line << "\n";
    progress.update((m.getTime() - begin).toSec(), pipeline.stats());
  }
  const std::vector<e2vins::FrameReport> last_reports = pipeline.finish();
  writeVio(last_reports, outputs.get());
  if (options.verbose) logFrames(last_reports);
  for (const std::string& line : pipeline.takeLog()) std::cerr << "e2vins_offline: " << line << "\n";
  const double wall = progress.wallSeconds();
  const double data_seconds = (end - begin).toSec();
  progress.update(data_seconds, pipeline.stats(), true);

  const e2vins::PipelineStats& stats = pipeline.stats();
  e2vins::JsonObject summary;
  summary.set("config", config.source_file);
  summary.set("bag", options.bag);
  summary.set("mode", e2vins::toString(config.dynamicity_mode));
  addSequenceMeta(options.bag, &summary);
  summary.setBool("initialized", stats.initialized);
  summary.set("time_to_initialize_s", stats.initialized ? stats.init_t - stats.first_frame_t : -1.0);
  summary.set("init_attempts", static_cast<int64_t>(stats.init_attempts));
  summary.set("init_refused_by_first_solve", static_cast<int64_t>(stats.init_refused_by_first_solve));
  summary.set("tracks_dropped_as_moving", static_cast<int64_t>(stats.track_losses.moving_against_camera));
  e2vins::JsonObject losses;
  losses.set("no_match", static_cast<int64_t>(stats.track_losses.no_match));
  losses.set("failed_flow_back", static_cast<int64_t>(stats.track_losses.failed_flow_back));
  losses.set("crowded", static_cast<int64_t>(stats.track_losses.crowded));
  losses.set("off_epipolar", static_cast<int64_t>(stats.track_losses.off_epipolar));
  losses.set("moving_against_camera", static_cast<int64_t>(stats.track_losses.moving_against_camera));
  summary.set("tracks_lost", losses);
  summary.set("frames_at_rest", static_cast<int64_t>(stats.frames_at_rest));
  summary.set("imu_noise_sigma_scale", stats.imu_noise_sigma_scale);
  summary.set("td_s", stats.td);
  const e2vins::TrackLifeSummary lives = pipeline.trackLives();
  summary.set("track_life_median_frames", lives.median_frames);
  summary.set("track_life_p90_frames", lives.p90_frames);
  summary.set("track_life_share_at_least_10", lives.share_at_least_10);
  summary.set("images", static_cast<int64_t>(stats.images));
  if (config.stereo()) {
    summary.set("right_images", static_cast<int64_t>(stats.right_images));
    summary.set("stereo_frames", static_cast<int64_t>(stats.stereo_frames));
  }
  summary.set("frames", static_cast<int64_t>(stats.frames_processed));
  summary.set("poses_written", static_cast<int64_t>(outputs->posesWritten()));
  summary.set("imu_samples", static_cast<int64_t>(stats.imu_samples));
  summary.set("event_packets", static_cast<int64_t>(stats.event_packets));
  summary.set("resets", static_cast<int64_t>(stats.resets));
  summary.setStrings("reset_reasons", stats.reset_reasons);
  e2vins::JsonObject dropped;
  for (const auto& kv : stats.dropped) dropped.set(kv.first, static_cast<int64_t>(kv.second));
  summary.set("dropped", dropped);
  summary.setBool("events_absent", stats.events_absent);
  summary.set("median_solve_ms", median(stats.solve_ms));
  summary.set("start_s", options.start);  // repeats of one sequence differ only here (tools/run_suite --repeats)
  summary.set("data_duration_s", data_seconds);
  summary.set("wall_time_s", wall);
  summary.set("real_time_factor", wall > 0 ? data_seconds / wall : 0.0);
  summary.setBool("deterministic", options.deterministic);
  summary.setBool("sequential", options.sequential);
  outputs->flush();
  outputs->writeSummary(summary);
  if (!options.quiet)
    std::fprintf(stderr, "[e2vins_offline] done: %llu frames, %zu poses, %llu resets, %.1fx real time -> %s\n",
                 static_cast<unsigned long long>(stats.frames_processed), outputs->posesWritten(),
                 static_cast<unsigned long long>(stats.resets), wall > 0 ? data_seconds / wall : 0.0,
                 options.out.c_str());
  return 0;
}
