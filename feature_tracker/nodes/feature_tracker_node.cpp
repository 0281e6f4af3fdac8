// ROS adapter around e2vins::FeatureTracker: images (and optional
// dynamicity maps) in, sensor_msgs/PointCloud features and a track image out.
// Stereo configs also take image1_topic: the cam0 features are matched into
// the cam1 image of the same stamp and published as camera 1 observations
// (camera_of_point = 1, same id) in the same message.
#include <cmath>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include <cv_bridge/cv_bridge.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud.h>

#include "e2vins/common/config.h"
#include "node_config.h"
#include "e2vins/feature_tracker/feature_tracker.h"
#include "e2vins/feature_tracker/grayscale.h"
#include "e2vins/feature_tracker/stereo_image_buffer.h"
#include "e2vins/feature_tracker/stereo_matcher.h"
#include "feature_msg.h"
#include "image_msg_check.h"

namespace e2vins {
namespace {

constexpr double kStampMatchTolerance = 1e-3;  // s, image vs dynamicity map (and cam0 vs cam1)
constexpr size_t kMaxPendingImages = 3;        // wait at most this many frames for a map or cam1 image
constexpr double kMaxRightImageWait = 0.1;     // s of newer cam0 images to wait for a cam1 image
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
    if (config.stereo()) {
      stereo_ = std::make_unique<StereoMatcher>(config);
      right_sub_ = nh.subscribe(config.image1_topic, 100, &FeatureTrackerNode::onRightImage, this);
      ROS_INFO("feature_tracker: stereo, matching into %s", config.image1_topic.c_str());
    }
    ROS_INFO("feature_tracker: tracking %s (%dx%d), max_cnt %d, min_dist %d, freq %.1f Hz",
             config.image0_topic.c_str(), tracker_.imageWidth(), tracker_.imageHeight(),
             config.max_cnt, config.min_dist, config.freq);
  }

 private:
  struct PendingImage {
    ros::Time stamp;
    cv::Mat gray;
    cv::Mat right;  // stereo: the cam1 image once paired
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
    cv::Mat gray;
    if (!decodeImage(msg, "image", &gray)) return;
    have_last_stamp_ = true;
    last_stamp_ = t;
    pending_.push_back({msg->header.stamp, gray, cv::Mat()});
    processPending();
  }

  void onRightImage(const sensor_msgs::ImageConstPtr& msg) {
    cv::Mat gray;
    if (!decodeImage(msg, "cam1 image", &gray)) return;
    // The buffer notices a restarted stream (jump back) by itself.
    if (!right_images_.addRight(msg->header.stamp.toSec(), gray)) {
      ++dropped_right_out_of_order_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: cam1 image at %.6f out of order, dropped (%zu so far)",
                        msg->header.stamp.toSec(), dropped_right_out_of_order_);
      return;
    }
    processPending();
  }

  // Size, buffer and encoding checks of an image message, then mono8 (a
  // copy of its own). False, counted and warned about, on a bad message.
  bool decodeImage(const sensor_msgs::ImageConstPtr& msg, const char* what, cv::Mat* gray) {
    if (static_cast<int>(msg->width) != tracker_.imageWidth() ||
        static_cast<int>(msg->height) != tracker_.imageHeight()) {
      ++dropped_wrong_size_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: %s is %ux%u but the config says %dx%d, dropped (%zu so far)",
                        what, msg->width, msg->height, tracker_.imageWidth(), tracker_.imageHeight(),
                        dropped_wrong_size_);
      return false;
    }
    std::string buffer_error;
    if (!image_msg::bufferIsConsistent(*msg, &buffer_error)) {
      ++dropped_bad_encoding_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: %s, dropped (%zu so far)", buffer_error.c_str(),
                        dropped_bad_encoding_);
      return false;
    }
    try {
      // Our own check first: it names the encodings we do read.
      if (!isSupportedEncoding(msg->encoding)) toGrayscale(msg->encoding, cv::Mat());
      *gray = toGrayscale(msg->encoding, cv_bridge::toCvShare(msg)->image).clone();
    } catch (const std::exception& e) {  // ImageEncodingError or cv_bridge::Exception
      ++dropped_bad_encoding_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: %s, dropped (%zu so far)", e.what(),
                        dropped_bad_encoding_);
      return false;
    }
    return true;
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
  // frames are waiting) is tracked without. Stereo frames wait the same way
  // for their cam1 image, and go on mono without it.
  void processPending() {
    while (!pending_.empty()) {
      PendingImage& img = pending_.front();
      const DynamicityMap* map = mapFor(img.stamp);
      const bool give_up = maps_.empty() || maps_.back().stamp > img.stamp ||
                           (img.stamp - maps_.back().stamp).toSec() > kMapStreamStalled ||
                           pending_.size() > kMaxPendingImages;
      if (map == nullptr && !give_up) break;
      if (stereo_ && !pairWithRightImage(&img)) break;
      trackAndPublish(img, map != nullptr ? &map->map : nullptr);
      pending_.pop_front();
    }
    if (stereo_) {
      const uint64_t unpaired = right_images_.takeDiscardedCount();
      if (unpaired > 0) {
        dropped_right_unpaired_ += unpaired;
        ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: cam1 image without a cam0 image, dropped (%zu so far)",
                          dropped_right_unpaired_);
      }
    }
  }

  // False while the cam1 image of the oldest waiting frame may still come.
  bool pairWithRightImage(PendingImage* img) {
    const double t = img->stamp.toSec();
    if (img->right.empty()) img->right = right_images_.takeFor(t);
    return !img->right.empty() || !right_images_.mayStillArrive(t) || pending_.size() > kMaxPendingImages ||
           (pending_.back().stamp - img->stamp).toSec() > kMaxRightImageWait;
  }

  // Appends the camera 1 matches of a published stereo frame.
  void addStereoMatches(const PendingImage& img, FeatureFrame* frame) {
    if (img.right.empty()) {
      ++frames_without_right_;
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: no %s image for %.6f, published mono (%zu so far)",
                        config_.image1_topic.c_str(), img.stamp.toSec(), frames_without_right_);
      return;
    }
    try {
      const std::vector<FeatureObservation> matches = stereo_->match(img.gray, img.right, *frame);
      frame->features.insert(frame->features.end(), matches.begin(), matches.end());
    } catch (const TrackerInputError& e) {
      ROS_WARN_THROTTLE(kWarnPeriod, "feature_tracker: %s, published mono", e.what());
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
    if (stereo_) addStereoMatches(img, &frame);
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
  std::unique_ptr<StereoMatcher> stereo_;  // stereo configs only
  StereoImageBuffer right_images_{kStampMatchTolerance};
  ros::Publisher feature_pub_, track_pub_;
  ros::Subscriber image_sub_, dyn_sub_, right_sub_;
  std::deque<PendingImage> pending_;
  std::deque<DynamicityMap> maps_;
  bool have_last_stamp_ = false, have_tracked_ = false;
  double last_stamp_ = 0.0, last_tracked_ = 0.0;
  size_t dropped_out_of_order_ = 0, dropped_wrong_size_ = 0, dropped_bad_encoding_ = 0,
         dropped_bad_maps_ = 0, dropped_right_out_of_order_ = 0, dropped_right_unpaired_ = 0,
         frames_without_right_ = 0;
};

}  // namespace
}  // namespace e2vins

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv, argv + argc);  // before ros::init removes the remappings
  ros::init(argc, argv, "feature_tracker");
  ros::NodeHandle nh, pnh("~");
  e2vins::Config config;
  if (!e2vins::loadNodeConfig(pnh, "feature_tracker", args, &config)) return 1;
  try {
    e2vins::FeatureTrackerNode node(nh, pnh, config);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("%s", e.what());
    return 1;
  }
  return 0;
}
