// add_events_to_bag: copies every message of a bag (same record times and
// connection headers) and adds an EventArray topic converted from one of its
// image topics with e2vins::FramesToEvents. No roscore needed.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>

#include "e2vins/common/config.h"
#include "e2vins/event_frontend/frames_to_events.h"
#include "event_message.h"
#include "image_message_frame.h"

namespace e2vins {
namespace {

constexpr const char* kUsage =
    "usage: add_events_to_bag --bag IN.bag --out OUT.bag --image-topic T --events-topic E\n"
    "                         [--config C.yaml] [--type dvs|dv_ros] [--linear | --flow] [--substeps N]\n"
    "                         [--flow-step PX] [--quiet]\n"
    "  Copies IN to OUT and adds events converted from the frames on T as E.\n"
    "  --config: synth_* keys set the event model (defaults otherwise); its image0_topic and\n"
    "            event_topic stand in for --image-topic / --events-topic when those are not given.\n"
    "  --type: dvs_msgs/EventArray (default) or dv_ros_msgs/EventArray.\n"
    "  --flow (default): interpolate between frames along dense optical flow, so that events\n"
    "            keep the timing of moving edges; --linear: per pixel on a straight line (faster,\n"
    "            but a moving edge then fades in place, which blurs the event timing).\n"
    "  --substeps: at least this many log-intensity sub-samples per frame interval (default 3);\n"
    "            more where the image moves (flow) or changes (linear).\n"
    "  --flow-step: px of motion per sub-sample with --flow (default 6).";

struct ToolOptions {
  std::string bag, out, image_topic, events_topic, config;
  EventMessageKind kind = EventMessageKind::kDvs;
  int substeps = FramesToEvents::kDefaultSubsteps;
  double flow_step = FramesToEvents::kDefaultFlowStep;
  bool quiet = false;
  FrameInterpolation interpolation = FrameInterpolation::kFlow;
};

bool parseArgs(int argc, char** argv, ToolOptions* o, bool* help, std::string* error) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      *help = true;
      return true;
    }
    if (arg == "--quiet") {
      o->quiet = true;
      continue;
    }
    if (arg == "--flow" || arg == "--linear") {
      o->interpolation = arg == "--flow" ? FrameInterpolation::kFlow : FrameInterpolation::kLinear;
      continue;
    }
    if (i + 1 >= argc) {
      *error = arg.rfind("--", 0) == 0 ? arg + " needs a value" : "unexpected argument '" + arg + "'";
      return false;
    }
    const std::string value = argv[++i];
    if (arg == "--bag") {
      o->bag = value;
    } else if (arg == "--out") {
      o->out = value;
    } else if (arg == "--image-topic") {
      o->image_topic = value;
    } else if (arg == "--events-topic") {
      o->events_topic = value;
    } else if (arg == "--config") {
      o->config = value;
    } else if (arg == "--type") {
      if (!parseEventMessageKind(value, &o->kind)) {
        *error = "--type '" + value + "' is not dvs or dv_ros";
        return false;
      }
    } else if (arg == "--substeps") {
      char* end = nullptr;
      const long n = std::strtol(value.c_str(), &end, 10);
      if (end == value.c_str() || *end != '\0' || n < 1 || n > FramesToEvents::kMaxSubsteps) {
        *error = "--substeps '" + value + "' is not an integer in [1, " +
                 std::to_string(FramesToEvents::kMaxSubsteps) + "]";
        return false;
      }
      o->substeps = static_cast<int>(n);
    } else if (arg == "--flow-step") {
      char* end = nullptr;
      const double px = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0' || !(px > 0.0) || px > 1000.0) {
        *error = "--flow-step '" + value + "' is not a length in (0, 1000] px";
        return false;
      }
      o->flow_step = px;
    } else {
      *error = "unknown option '" + arg + "'";
      return false;
    }
  }
  return true;
}

// Record time of an event packet: the frame's record time shifted by how far
// the packet stamp lies before the frame stamp, so playback keeps them close.
ros::Time packetRecordTime(const ros::Time& frame_record, double frame_stamp, double packet_stamp) {
  const double shift = frame_stamp - packet_stamp;
  if (!(shift > 0.0) || frame_record.toSec() <= shift) return frame_record;
  return frame_record - ros::Duration(shift);
}

int run(const ToolOptions& o, const EventSynthesisConfig& synthesis) {
  rosbag::Bag in;
  try {
    in.open(o.bag, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "add_events_to_bag: cannot read bag %s: %s\n", o.bag.c_str(), e.what());
    return 1;
  }
  rosbag::View view(in);
  std::map<std::string, std::string> topic_types;
  for (const rosbag::ConnectionInfo* c : view.getConnections()) topic_types[c->topic] = c->datatype;
  const auto image = topic_types.find(o.image_topic);
  if (image == topic_types.end()) {
    std::string topics;
    for (const auto& [topic, type] : topic_types) topics += (topics.empty() ? "" : ", ") + topic;
    std::fprintf(stderr, "add_events_to_bag: %s has no topic %s (it has: %s)\n", o.bag.c_str(),
                 o.image_topic.c_str(), topics.c_str());
    return 1;
  }
  if (image->second != "sensor_msgs/Image") {
    std::fprintf(stderr, "add_events_to_bag: %s in %s is %s, not sensor_msgs/Image\n", o.image_topic.c_str(),
                 o.bag.c_str(), image->second.c_str());
    return 1;
  }
  if (topic_types.count(o.events_topic)) {
    std::fprintf(stderr, "add_events_to_bag: %s already has a topic %s (%s); choose another --events-topic\n",
                 o.bag.c_str(), o.events_topic.c_str(), topic_types[o.events_topic].c_str());
    return 1;
  }

  rosbag::Bag out;
  try {
    out.open(o.out, rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "add_events_to_bag: cannot write bag %s: %s\n", o.out.c_str(), e.what());
    return 1;
  }

  std::unique_ptr<FramesToEvents> converter;
  topic_tools::ShapeShifter message;
  morphToEventArray(o.kind, &message);
  std::vector<Event> events;
  const size_t total = view.size();
  size_t copied = 0, frames = 0, dropped = 0, packets = 0, event_count = 0, on_count = 0;
  uint32_t seq = 0;
  auto last_report = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  for (const rosbag::MessageInstance& m : view) {
    out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
    ++copied;
    // Progress at most twice a second, and once at the end.
    const auto now = std::chrono::steady_clock::now();
    if (!o.quiet && (copied == total || now - last_report > std::chrono::milliseconds(500))) {
      last_report = now;
      std::fprintf(stderr, "\radd_events_to_bag: %3d%%  %zu frames, %.2f M events",
                   static_cast<int>(100 * copied / std::max<size_t>(total, 1)), frames, event_count * 1e-6);
    }
    if (m.getTopic() != o.image_topic) continue;

    const sensor_msgs::ImageConstPtr msg = m.instantiate<sensor_msgs::Image>();
    cv::Mat frame;
    std::string error;
    if (!msg) {
      error = "message is not a sensor_msgs/Image";
    } else if (imageMessageToFrame(msg, &frame, &error) && !converter) {
      try {
        converter = std::make_unique<FramesToEvents>(frame.cols, frame.rows, synthesis, o.substeps, true,
                                                     o.interpolation);
        converter->setFlowStep(o.flow_step);
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "\nadd_events_to_bag: %s\n", e.what());
        return 1;
      }
    }
    const double t = msg ? msg->header.stamp.toSec() : 0.0;
    const double t_prev = converter ? converter->lastFrameTime() : 0.0;
    const bool had_frame = converter && converter->initialized();
    events.clear();
    // addFrame refuses out-of-order stamps and size changes, naming them in error.
    if (error.empty() && !converter->addFrame(frame, t, &events, &error) && error.empty()) error = "refused";
    if (!error.empty()) {
      if (++dropped <= 5) {
        std::fprintf(stderr, "\nadd_events_to_bag: frame %zu on %s at %.9f dropped: %s\n", frames + dropped,
                     o.image_topic.c_str(), m.getTime().toSec(), error.c_str());
      }
      continue;
    }
    ++frames;
    if (!had_frame) continue;
    for (const EventChunk& chunk : splitIntoPackets(events, t_prev, t)) {
      fillEventArray(chunk, seq++, msg->header.frame_id, frame.cols, frame.rows, &message);
      out.write(o.events_topic, packetRecordTime(m.getTime(), t, chunk.stamp), message);
      ++packets;
    }
    event_count += events.size();
    for (const Event& e : events) on_count += e.polarity ? 1 : 0;
  }
  out.close();
  if (!o.quiet) std::fprintf(stderr, "\n");
  if (frames < 2) {
    std::fprintf(stderr, "add_events_to_bag: only %zu usable frame(s) on %s: no events written\n", frames,
                 o.image_topic.c_str());
    return 1;
  }
  std::printf("add_events_to_bag: %s: %zu messages copied, %zu frames -> %zu events (%.3f ON) in %zu packets of %s on "
              "%s%s\n",
              o.out.c_str(), copied, frames, event_count, event_count ? double(on_count) / event_count : 0.0, packets,
              eventArrayDataType(o.kind), o.events_topic.c_str(),
              dropped ? (", " + std::to_string(dropped) + " frames dropped").c_str() : "");
  return 0;
}

}  // namespace
}  // namespace e2vins

int main(int argc, char** argv) {
  using namespace e2vins;
  ToolOptions options;
  bool help = false;
  std::string error;
  if (!parseArgs(argc, argv, &options, &help, &error)) {
    std::fprintf(stderr, "add_events_to_bag: %s\n%s\n", error.c_str(), kUsage);
    return 2;
  }
  if (help) {
    std::printf("%s\n", kUsage);
    return 0;
  }
  EventSynthesisConfig synthesis;
  if (!options.config.empty()) {
    try {
      const Config config = loadConfig(options.config);
      synthesis = config.event_synthesis;
      if (options.image_topic.empty()) options.image_topic = config.image0_topic;
      if (options.events_topic.empty()) options.events_topic = config.event_topic;
      for (const std::string& w : config.warnings) std::fprintf(stderr, "add_events_to_bag: %s\n", w.c_str());
    } catch (const std::exception& e) {  // ConfigError names key and file
      std::fprintf(stderr, "add_events_to_bag: %s\n", e.what());
      return 2;
    }
  }
  for (const auto& [flag, value] : {std::pair<const char*, const std::string*>{"--bag", &options.bag},
                                    {"--out", &options.out},
                                    {"--image-topic", &options.image_topic},
                                    {"--events-topic", &options.events_topic}}) {
    if (value->empty()) {
      std::fprintf(stderr, "add_events_to_bag: %s is required\n%s\n", flag, kUsage);
      return 2;
    }
  }
  std::error_code ec;
  if (std::filesystem::equivalent(options.bag, options.out, ec)) {
    std::fprintf(stderr, "add_events_to_bag: --out must differ from --bag (%s)\n", options.bag.c_str());
    return 2;
  }
  try {
    return run(options, synthesis);
  } catch (const std::exception& e) {  // rosbag errors on a corrupt input
    std::fprintf(stderr, "\nadd_events_to_bag: %s\n", e.what());
    return 1;
  }
}
