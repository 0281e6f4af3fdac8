// ROS adapter around e2vins::FramesToEvents: turns the config's image0_topic
// into an EventArray topic in line with `rosbag play`. Private parameters:
// ~config_file (required), ~message_type (dvs | dv_ros, default dvs),
// ~substeps (minimum sub-samples per frame interval, default 3; flow mode adds
// more where the motion is large), ~packet_length (s, default 0.01),
// ~interpolation (flow | linear, default flow: linear fades moving edges in
// place and loses their timing).
#include <memory>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <topic_tools/shape_shifter.h>

#include "e2vins/common/config.h"
#include "node_config.h"
#include "e2vins/event_frontend/frames_to_events.h"
#include "event_message.h"
#include "image_message_frame.h"

namespace e2vins {
namespace {

constexpr double kWarnPeriod = 5.0;  // s between repeated warnings
constexpr const char* kDefaultEventTopic = "/cam0/events";

struct NodeOptions {
  EventMessageKind kind = EventMessageKind::kDvs;
  int substeps = FramesToEvents::kDefaultSubsteps;
  double packet_length = FramesToEvents::kDefaultPacketLength;
  FrameInterpolation interpolation = FrameInterpolation::kFlow;
};

class FramesToEventsNode {
 public:
  FramesToEventsNode(ros::NodeHandle& nh, const Config& config, const NodeOptions& options)
      : config_(config), options_(options) {
    const std::string event_topic = config.event_topic.empty() ? kDefaultEventTopic : config.event_topic;
    morphToEventArray(options.kind, &message_);
    event_pub_ = message_.advertise(nh, event_topic, 100);
    image_sub_ = nh.subscribe(config.image0_topic, 100, &FramesToEventsNode::onImage, this);
    ROS_INFO("frames_to_events: %s -> %s (%s), thresholds +%.3f/-%.3f, substeps %d, packets %.1f ms",
             config.image0_topic.c_str(), event_topic.c_str(), eventArrayDataType(options.kind),
             config.event_synthesis.threshold_pos, config.event_synthesis.threshold_neg, options.substeps,
             options.packet_length * 1e3);
  }

 private:
  void onImage(const sensor_msgs::ImageConstPtr& msg) {
    cv::Mat frame;
    std::string error;
    if (!imageMessageToFrame(msg, &frame, &error)) {
      ROS_WARN_THROTTLE(kWarnPeriod, "frames_to_events: %s, dropped (%zu so far)", error.c_str(), ++dropped_);
      return;
    }
    if (!converter_) {
      // The first frame fixes the size; the synthesizer validates the config.
      try {
        converter_ = std::make_unique<FramesToEvents>(frame.cols, frame.rows, config_.event_synthesis,
                                                      options_.substeps, true, options_.interpolation);
      } catch (const std::invalid_argument& e) {
        ROS_FATAL("frames_to_events: %s", e.what());
        ros::shutdown();
        return;
      }
    }
    const double t = msg->header.stamp.toSec();
    const double t_prev = converter_->lastFrameTime();
    const bool had_frame = converter_->initialized();
    events_.clear();
    if (!converter_->addFrame(frame, t, &events_, &error)) {
      // Out-of-order stamps and size changes land here; the error names itself.
      ROS_WARN_THROTTLE(kWarnPeriod, "%s: frame dropped (%zu so far)", error.c_str(), ++dropped_);
      return;
    }
    if (!had_frame) return;  // the first frame only sets the references
    for (const EventChunk& chunk : splitIntoPackets(events_, t_prev, t, options_.packet_length)) {
      fillEventArray(chunk, seq_++, msg->header.frame_id, frame.cols, frame.rows, &message_);
      event_pub_.publish(message_);
    }
  }

  const Config& config_;
  NodeOptions options_;
  std::unique_ptr<FramesToEvents> converter_;
  std::vector<Event> events_;
  topic_tools::ShapeShifter message_;
  ros::Publisher event_pub_;
  ros::Subscriber image_sub_;
  uint32_t seq_ = 0;
  size_t dropped_ = 0;
};

}  // namespace
}  // namespace e2vins

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv, argv + argc);  // before ros::init removes the remappings
  ros::init(argc, argv, "frames_to_events");
  ros::NodeHandle nh("~");
  e2vins::Config config;
  if (!e2vins::loadNodeConfig(nh, "frames_to_events", args, &config)) return 1;

  e2vins::NodeOptions options;
  const std::string type = nh.param<std::string>("message_type", "dvs");
  if (!e2vins::parseEventMessageKind(type, &options.kind)) {
    ROS_FATAL("frames_to_events: ~message_type '%s' is not dvs or dv_ros", type.c_str());
    return 1;
  }
  const std::string interpolation = nh.param<std::string>("interpolation", "flow");
  if (interpolation == "flow") {
    options.interpolation = e2vins::FrameInterpolation::kFlow;
  } else if (interpolation != "linear") {
    ROS_FATAL("frames_to_events: ~interpolation '%s' is not flow or linear", interpolation.c_str());
    return 1;
  }
  options.substeps = nh.param("substeps", options.substeps);
  options.packet_length = nh.param("packet_length", options.packet_length);
  if (options.substeps < 1 || options.substeps > e2vins::FramesToEvents::kMaxSubsteps) {
    ROS_FATAL("frames_to_events: ~substeps %d is not in [1, %d]", options.substeps,
              e2vins::FramesToEvents::kMaxSubsteps);
    return 1;
  }
  if (!(options.packet_length > 0.0 && options.packet_length <= 1.0)) {
    ROS_FATAL("frames_to_events: ~packet_length %g is not in (0, 1] s", options.packet_length);
    return 1;
  }
  if (config.image0_topic.empty()) {
    ROS_FATAL("%s: image0_topic is empty", config.source_file.c_str());
    return 1;
  }
  ros::NodeHandle topics;  // config topics are resolved in the node's namespace, not under ~
  e2vins::FramesToEventsNode node(topics, config, options);
  ros::spin();
  return 0;
}
