// ROS adapter of the event front end: events (any EventArray flavour, via
// ShapeShifter + our codec), IMU and image header stamps in; per frame the
// compensated event count (mono8) and dynamicity D * 65535 (mono16) out,
// stamped with the frame time. All the work is in e2vins_event_frontend.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <topic_tools/shape_shifter.h>

#include "e2vins/common/config.h"
#include "imu_msg.h"
#include "node_config.h"
#include "e2vins/event_frontend/event_codec.h"
#include "e2vins/event_frontend/event_frontend.h"

namespace e2vins {
namespace {

// A step back in time larger than this means the source restarted (bag looped).
constexpr double kTimeJumpBack = 1.0;  // s
// Event packets this far from the IMU clock are dropped: one stray stamp
// would otherwise make every later event look backwards.
constexpr double kMaxEventOffset = 1.0;  // s

std::vector<uint8_t> rawBytes(const topic_tools::ShapeShifter& msg) {
  std::vector<uint8_t> bytes(msg.size());
  ros::serialization::OStream stream(bytes.data(), static_cast<uint32_t>(bytes.size()));
  msg.write(stream);
  return bytes;
}

sensor_msgs::Image toImage(const cv::Mat& map, bool sixteen_bit, double scale, const ros::Time& stamp,
                           const std::string& frame_id) {
  sensor_msgs::Image img;
  img.header.stamp = stamp;
  img.header.frame_id = frame_id;
  img.height = static_cast<uint32_t>(map.rows);
  img.width = static_cast<uint32_t>(map.cols);
  img.encoding = sixteen_bit ? "mono16" : "mono8";
  img.is_bigendian = 0;
  img.step = img.width * (sixteen_bit ? 2 : 1);
  img.data.resize(static_cast<size_t>(img.step) * img.height);
  const double top = sixteen_bit ? 65535.0 : 255.0;
  for (int y = 0; y < map.rows; ++y) {
    const float* row = map.ptr<float>(y);
    for (int x = 0; x < map.cols; ++x) {
      const double v = std::min(top, std::max(0.0, row[x] * scale + 0.5));
      const size_t i = static_cast<size_t>(y) * img.step;
      if (sixteen_bit) {
        const uint16_t q = static_cast<uint16_t>(v);
        img.data[i + 2 * x] = static_cast<uint8_t>(q & 0xff);  // little endian
        img.data[i + 2 * x + 1] = static_cast<uint8_t>(q >> 8);
      } else {
        img.data[i + x] = static_cast<uint8_t>(v);
      }
    }
  }
  return img;
}

class EventFrontendNode {
 public:
  // Outputs go under the node's private namespace; the config's input topics
  // resolve like any ROS name (relative ones in the node's namespace).
  EventFrontendNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const Config& config)
      : config_(config), frontend_(config) {
    count_pub_ = pnh.advertise<sensor_msgs::Image>("event_count", 5);
    dyn_pub_ = pnh.advertise<sensor_msgs::Image>("dynamicity", 5);
    event_sub_ = nh.subscribe(config.event_topic, 100, &EventFrontendNode::onEvents, this);
    if (config.use_imu)  // imu: 0 (stereo visual odometry): events without the IMU's rotation
      imu_sub_ = nh.subscribe(config.imu_topic, 2000, &EventFrontendNode::onImu, this,
                              ros::TransportHints().tcpNoDelay());
    image_sub_ = nh.subscribe(config.image0_topic, 20, &EventFrontendNode::onImage, this);
    ROS_INFO("event front end: events %s, imu %s, frames from %s, window %.3f s",
             config.event_topic.c_str(), config.imu_topic.c_str(), config.image0_topic.c_str(),
             config.event_window);
  }

 private:
  void onEvents(const topic_tools::ShapeShifter::ConstPtr& msg) {
    if (refused_) return;
    if (!type_checked_) {
      std::string error;
      if (!recognizeEventArrayType(msg->getDataType(), msg->getMD5Sum(), &kind_, &error)) {
        ROS_ERROR("%s: %s (ignoring this topic)", config_.event_topic.c_str(), error.c_str());
        refused_ = true;
        return;
      }
      type_checked_ = true;
    }
    const std::vector<uint8_t> bytes = rawBytes(*msg);
    EventPacket packet;
    std::string error;
    if (!decoder_.decode(kind_, bytes.data(), bytes.size(), &packet, &error)) {
      if (bad_packets_++ == 0) ROS_ERROR("%s: %s", config_.event_topic.c_str(), error.c_str());
      return;
    }
    if (!packet.frame_id.empty()) frame_id_ = packet.frame_id;
    const double imu_t = frontend_.gyro().newestTime();
    if (!packet.events.empty() && !frontend_.gyro().empty() &&
        !(std::abs(packet.events.front().t - imu_t) <= kMaxEventOffset &&
          std::abs(packet.events.back().t - imu_t) <= kMaxEventOffset)) {
      ROS_WARN_THROTTLE(5.0, "%s: packet at %.3f s is %.1f s away from the IMU time, dropped",
                        config_.event_topic.c_str(), packet.events.front().t, packet.events.front().t - imu_t);
      return;
    }
    frontend_.addEvents(packet.events);
    if (!events_seen_ && frontend_.buffer().hasEvents()) events_seen_ = true;
    processReadyFrames();
  }

  void onImu(const sensor_msgs::Imu::ConstPtr& msg) {
    const ImuSample s = imuSampleFromMessage(*msg);
    if (s.t < frontend_.gyro().newestTime() - kTimeJumpBack) restart("IMU time jumped back");
    frontend_.addImu(s);
    processReadyFrames();
  }

  // Any message with a std_msgs/Header first (Image, CompressedImage): only
  // its stamp is needed, read from the raw bytes (seq, sec, nsec).
  void onImage(const topic_tools::ShapeShifter::ConstPtr& msg) {
    const std::vector<uint8_t> bytes = rawBytes(*msg);
    if (bytes.size() < 12) return;
    uint32_t sec = 0, nsec = 0;
    std::memcpy(&sec, bytes.data() + 4, 4);
    std::memcpy(&nsec, bytes.data() + 8, 4);
    if (nsec >= 1000000000u) return;  // not a header stamp
    const ros::Time stamp(sec, nsec);
    if (!events_seen_) {
      if (first_frame_wall_ == 0.0) first_frame_wall_ = ros::WallTime::now().toSec();
      if (!warned_no_events_ && ros::WallTime::now().toSec() - first_frame_wall_ > 5.0) {
        ROS_WARN("no events on %s yet: publishing nothing (the estimator runs without events)",
                 config_.event_topic.c_str());
        warned_no_events_ = true;
      }
      return;
    }
    if (!last_frame_stamp_.isZero() && stamp.toSec() < last_frame_stamp_.toSec() - kTimeJumpBack)
      restart("frame time jumped back");
    if (!last_frame_stamp_.isZero() && stamp <= last_frame_stamp_) {
      ROS_WARN_THROTTLE(5.0, "%s: frame at %.6f not after %.6f, skipped", config_.image0_topic.c_str(),
                        stamp.toSec(), last_frame_stamp_.toSec());
      return;
    }
    last_frame_stamp_ = stamp;
    pending_.push_back(stamp);
    processReadyFrames();
  }

  // A bag restarted or looped: start over rather than refuse everything until
  // the old time is passed again.
  void restart(const char* reason) {
    ROS_WARN("event front end: %s (bag restarted or looped), starting over", reason);
    frontend_ = EventFrontend(config_);
    pending_.clear();
    last_frame_stamp_ = ros::Time();
  }

  // A frame is processed once the IMU and the events have reached its time,
  // or when later frames queue up behind it (a stalled stream).
  void processReadyFrames() {
    while (!pending_.empty()) {
      const ros::Time stamp = pending_.front();
      const double t = stamp.toSec();
      const bool lagging = pending_.size() > 3;
      const bool imu_ready = frontend_.gyro().newestTime() >= t;
      const bool events_ready = frontend_.buffer().newestTime() >= t;
      if (!lagging && !(imu_ready && events_ready)) return;
      pending_.pop_front();
      const EventFrontendResult r = frontend_.process(t);
      if (!r.enough_events) continue;
      publish(r, stamp);
    }
  }

  // Stamped with the frame's own header stamp, so that consumers can match
  // it exactly (a round trip through double seconds is off by ~100 ns).
  void publish(const EventFrontendResult& r, const ros::Time& stamp) {
    // Count scaled so that a few times the mean count of pixels with events is white.
    const cv::Scalar mean_count = cv::mean(r.count, r.count > 0.0f);
    const double scale = 255.0 / std::max(1.0, 4.0 * mean_count[0]);
    if (count_pub_.getNumSubscribers() > 0)
      count_pub_.publish(toImage(r.count, false, scale, stamp, frame_id_));
    dyn_pub_.publish(toImage(r.dynamicity, true, 65535.0, stamp, frame_id_));
  }

  const Config& config_;
  EventFrontend frontend_;
  ros::Publisher count_pub_, dyn_pub_;
  ros::Subscriber event_sub_, imu_sub_, image_sub_;
  std::deque<ros::Time> pending_;
  ros::Time last_frame_stamp_;
  std::string frame_id_ = "event_camera";
  bool type_checked_ = false, refused_ = false, events_seen_ = false, warned_no_events_ = false;
  EventMessageKind kind_ = EventMessageKind::kDvs;  // of the event topic, known after its first message
  EventMessageDecoder decoder_;
  double first_frame_wall_ = 0.0;
  uint64_t bad_packets_ = 0;
};

}  // namespace
}  // namespace e2vins

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv, argv + argc);  // before ros::init removes the remappings
  ros::init(argc, argv, "event_frontend");
  ros::NodeHandle nh, pnh("~");
  e2vins::Config config;
  if (!e2vins::loadNodeConfig(pnh, "event_frontend", args, &config)) return 1;
  if (!config.hasEvents()) {
    ROS_WARN("%s: event_topic is empty: the event front end publishes nothing",
             config.source_file.c_str());
    ros::spin();
    return 0;
  }
  try {
    e2vins::EventFrontendNode node(nh, pnh, config);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("event_frontend: %s", e.what());
    return 1;
  }
  return 0;
}
