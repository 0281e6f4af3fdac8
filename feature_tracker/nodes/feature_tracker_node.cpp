// ROS adapter around e2vins::FeatureTracker: images (and optional
// dynamicity maps) in, sensor_msgs/PointCloud features and a track image out.
#include <cmath>
#include <deque>
#include <string>

#include <cv_bridge/cv_bridge.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud.h>

#include "e2vins/common/config.h"
#include "node_config.h"
#include "e2vins/feature_tracker/feature_tracker.h"
#include "e2vins/feature_tracker/grayscale.h"
#include "feature_msg.h"
#include "image_msg_check.h"

namespace e2vins {
namespace {

constexpr double kStampMatchTolerance = 1e-3;  // s, image vs dynamicity map
constexpr size_t kMaxPendingImages = 3;        // wait at most this many frames for a map
constexpr size_t kMaxBufferedMaps = 30;
constexpr double kMapStreamStalled = 0.5;      // s: newest map this old, stop waiting
constexpr double kGapReset = 1.0;              // s without images: start the tracks afresh
constexpr double kTimeJumpBack = 1.0;          // s back in time: the source restarted
constexpr double kWarnPeriod = 5.0;            // s between repeated warnings

class FeatureTrackerNode {
 public:
  // Outputs and the dynamicity input live under the private namespace; the
  // config's image topic resolves like any ROS name (relative ones in the
  // node's namespace, not under ~).
  FeatureTrackerNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const Config& config)
      : config_(config), tracker_(config, 0) {
    feature_pub_ = pnh.advertise<sensor_msgs::PointCloud>("feature", 100);
    if (config.show_track) track_pub_ = pnh.advertise<sensor_msgs::Image>("feature_img", 10);
    image_sub_ = nh.subscribe(config.image0_topic, 100, &FeatureTrackerNode::onImage, this);
    dyn_sub_ = pnh.subscribe("dynamicity", 30, &FeatureTrackerNode::onDynamicity, this);
    ROS_INFO("feature_tracker: tracking %s (%dx%d), max_cnt %d, min_dist %d, freq %.1f Hz",
             config.image0_topic.c_str(), tracker_.imageWidth(), tracker_.imageHeight(),
             config.max_cnt, config.min_dist, config.freq);
  }

 private:
  struct PendingImage {
    ros::Time stamp;
    cv::Mat gray;
  };
  struct DynamicityMap {
    ros::Time stamp;
    cv::Mat map;  // CV_32F in [0, 1]
  };

  void onImage(const sensor_msgs::ImageConstPtr& msg) {
    const double t = msg->header.stamp.toSec();
    if (have_last_stamp_ && last_stamp_ - t > kTimeJumpBack) {
      // A bag restarted or looped: start over instead of refusing every frame
      // until the old time is passed again. Smaller steps back are dropped below.
      ROS_WARN("feature_tracker: image time jumped back %.2f s (bag restarted or looped), restarting the tracks",
               last_stamp_ - t);
      tracker_.reset();
      pending_.clear();
      maps_.clear();
      have_last_stamp_ = have_tracked_ = false;
    }
    if (have_last_stamp_ && t <= last_stamp_) {
      ++dropped_out_of_order_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: image at %.6f not after %.6f, dropped (%zu so far)",
                        t, last_stamp_, dropped_out_of_order_);
      return;
    }
    if (static_cast<int>(msg->width) != tracker_.imageWidth() ||
        static_cast<int>(msg->height) != tracker_.imageHeight()) {
      ++dropped_wrong_size_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: image is %ux%u but the config says %dx%d, dropped (%zu so far)",
                        msg->width, msg->height, tracker_.imageWidth(), tracker_.imageHeight(),
                        dropped_wrong_size_);
      return;
    }
    std::string buffer_error;
    if (!image_msg::bufferIsConsistent(*msg, &buffer_error)) {
      ++dropped_bad_encoding_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: %s, dropped (%zu so far)", buffer_error.c_str(),
                        dropped_bad_encoding_);
      return;
    }
    cv::Mat gray;
    try {
      // Our own check first: it names the encodings we do read.
      if (!isSupportedEncoding(msg->encoding)) toGrayscale(msg->encoding, cv::Mat());
      gray = toGrayscale(msg->encoding, cv_bridge::toCvShare(msg)->image).clone();
    } catch (const std::exception& e) {  // ImageEncodingError or cv_bridge::Exception
      ++dropped_bad_encoding_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: %s, dropped (%zu so far)", e.what(),
                        dropped_bad_encoding_);
      return;
    }
    have_last_stamp_ = true;
    last_stamp_ = t;
    pending_.push_back({msg->header.stamp, gray});
    processPending();
  }

  void onDynamicity(const sensor_msgs::ImageConstPtr& msg) {
    if (msg->encoding != "mono16" || static_cast<int>(msg->width) != tracker_.imageWidth() ||
        static_cast<int>(msg->height) != tracker_.imageHeight()) {
      ++dropped_bad_maps_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: dynamicity map must be mono16 %dx%d, got %s %ux%u, dropped (%zu so far)",
                        tracker_.imageWidth(), tracker_.imageHeight(), msg->encoding.c_str(),
                        msg->width, msg->height, dropped_bad_maps_);
      return;
    }
    std::string buffer_error;
    if (!image_msg::bufferIsConsistent(*msg, &buffer_error)) {
      ++dropped_bad_maps_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: dynamicity map: %s, dropped (%zu so far)",
                        buffer_error.c_str(), dropped_bad_maps_);
      return;
    }
    DynamicityMap entry{msg->header.stamp, {}};
    try {
      cv_bridge::toCvShare(msg)->image.convertTo(entry.map, CV_32F, 1.0 / 65535.0);
    } catch (const std::exception& e) {
      ++dropped_bad_maps_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: dynamicity map unreadable: %s", e.what());
      return;
    }
    maps_.push_back(std::move(entry));
    while (maps_.size() > kMaxBufferedMaps) maps_.pop_front();
    processPending();
  }

  const DynamicityMap* mapFor(const ros::Time& stamp) const {
    for (const DynamicityMap& m : maps_) {
      if (std::abs((m.stamp - stamp).toSec()) < kStampMatchTolerance) return &m;
    }
    return nullptr;
  }

  // Frames wait briefly for their dynamicity map once maps are flowing; a
  // frame whose map cannot come any more (a later one arrived, or too many
  // frames are waiting) is tracked without.
  void processPending() {
    while (!pending_.empty()) {
      const PendingImage& img = pending_.front();
      const DynamicityMap* map = mapFor(img.stamp);
      const bool give_up = maps_.empty() || maps_.back().stamp > img.stamp ||
                           (img.stamp - maps_.back().stamp).toSec() > kMapStreamStalled ||
                           pending_.size() > kMaxPendingImages;
      if (map == nullptr && !give_up) return;
      trackAndPublish(img, map != nullptr ? &map->map : nullptr);
      pending_.pop_front();
    }
  }

  void trackAndPublish(const PendingImage& img, const cv::Mat* map) {
    const double t = img.stamp.toSec();
    if (have_tracked_ && t - last_tracked_ > kGapReset) {
      ROS_WARN("feature_tracker: %.2f s without images, restarting the tracks", t - last_tracked_);
      tracker_.reset();
    }
    FeatureFrame frame;
    try {
      frame = tracker_.track(t, img.gray, map);
    } catch (const TrackerInputError& e) {
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: %s, dropped", e.what());
      return;
    }
    have_tracked_ = true;
    last_tracked_ = t;
    if (!tracker_.publishThisFrame()) return;
    sensor_msgs::PointCloud msg = feature_msg::toMsg(frame, "world");
    msg.header.stamp = img.stamp;  // exact, not via double
    feature_pub_.publish(msg);
    if (config_.show_track && track_pub_.getNumSubscribers() > 0) {
      std_msgs::Header header;
      header.stamp = img.stamp;
      header.frame_id = "world";
      track_pub_.publish(cv_bridge::CvImage(header, "bgr8", tracker_.trackImage()).toImageMsg());
    }
  }

  Config config_;
  FeatureTracker tracker_;
  ros::Publisher feature_pub_, track_pub_;
  ros::Subscriber image_sub_, dyn_sub_;
  std::deque<PendingImage> pending_;
  std::deque<DynamicityMap> maps_;
  bool have_last_stamp_ = false, have_tracked_ = false;
  double last_stamp_ = 0.0, last_tracked_ = 0.0;
  size_t dropped_out_of_order_ = 0, dropped_wrong_size_ = 0, dropped_bad_encoding_ = 0,
         dropped_bad_maps_ = 0;
};

}  // namespace
}  // namespace e2vins

int main(int argc, char** argv) {
  ros::init(argc, argv, "feature_tracker");
  ros::NodeHandle nh, pnh("~");
  e2vins::Config config;
  if (!e2vins::loadNodeConfig(pnh, "feature_tracker", &config)) return 1;
  try {
    e2vins::FeatureTrackerNode node(nh, pnh, config);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("%s", e.what());
    return 1;
  }
  return 0;
}
