// ROS adapter around the back half of e2vins::Pipeline: IMU, tracked features
// (~feature) and dynamicity maps (~dynamicity) in; odometry, path, tf, point
// cloud and the feature-weights image out, and the latest state at IMU rate
// (~imu_propagate); files into output_path (or, when that cannot be
// written, a fallback folder named in a warning).
// Config: `rosrun e2vins e2vins_estimator_node config.yaml` or ~config_file.
// Private parameters: ~mode (off | residual | events), ~world_frame [world],
// ~body_frame [body], ~camera_frame [camera] (tf and message frame ids),
// ~vins_topics [false]: also publish under VINS-Fusion's names
// (<ns>/vins_estimator/odometry, imu_propagate, camera_pose, extrinsic, path,
// point_cloud, image_track) for its rviz configs and scripts.
#include <deque>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <cv_bridge/cv_bridge.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <opencv2/imgproc.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud.h>
#include <tf2_ros/transform_broadcaster.h>

#include "feature_msg.h"
#include "image_msg_check.h"
#include "imu_msg.h"
#include "odometry_msg.h"
#include "e2vins/common/config.h"
#include "node_config.h"
#include "e2vins/estimator/estimator.h"
#include "e2vins/system/pipeline.h"
#include "e2vins/feature_tracker/grayscale.h"
#include "e2vins/system/weights_image.h"

namespace e2vins {
namespace {

constexpr double kMapMatchTolerance = 1e-3;  // s, features vs dynamicity map stamps
constexpr double kMaxMapWait = 0.1;          // s of IMU time to wait for a map
constexpr double kWarnPeriod = 5.0;

class EstimatorNode {
 public:
  // Outputs and the ~feature / ~dynamicity inputs are private names; the
  // config's IMU and image topics resolve like any ROS name (relative ones
  // in the node's namespace, not under ~).
  EstimatorNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const Config& config,
                std::unique_ptr<RunOutputs> outputs)
      : config_(config), outputs_(std::move(outputs)), pipeline_(config, outputs_.get(), backHalfOptions()) {
    world_frame_ = pnh.param<std::string>("world_frame", "world");
    body_frame_ = pnh.param<std::string>("body_frame", "body");
    camera_frame_ = pnh.param<std::string>("camera_frame", "camera");
    if (world_frame_.empty() || body_frame_.empty() || camera_frame_.empty() || world_frame_ == body_frame_ ||
        camera_frame_ == body_frame_ || camera_frame_ == world_frame_)
      throw std::runtime_error("~world_frame '" + world_frame_ + "', ~body_frame '" + body_frame_ +
                               "' and ~camera_frame '" + camera_frame_ + "' must be three different non-empty names");
    odometry_pub_ = pnh.advertise<nav_msgs::Odometry>("odometry", 100);
    imu_propagate_pub_ = pnh.advertise<nav_msgs::Odometry>("imu_propagate", 1000);
    camera_pose_pub_ = pnh.advertise<nav_msgs::Odometry>("camera_pose", 100);
    extrinsic_pub_ = pnh.advertise<nav_msgs::Odometry>("extrinsic", 100);
    path_pub_ = pnh.advertise<nav_msgs::Path>("path", 10);
    cloud_pub_ = pnh.advertise<sensor_msgs::PointCloud>("point_cloud", 10);
    weights_pub_ = pnh.advertise<sensor_msgs::Image>("feature_weights", 10);
    // VINS-Fusion's vins_node publishes from its private namespace /vins_estimator.
    ros::NodeHandle vins(nh, "vins_estimator");
    if (pnh.param("vins_topics", false) && vins.getNamespace() != pnh.getNamespace()) {
      vins_odometry_pub_ = vins.advertise<nav_msgs::Odometry>("odometry", 100);
      vins_imu_propagate_pub_ = vins.advertise<nav_msgs::Odometry>("imu_propagate", 1000);
      vins_camera_pose_pub_ = vins.advertise<nav_msgs::Odometry>("camera_pose", 100);
      vins_extrinsic_pub_ = vins.advertise<nav_msgs::Odometry>("extrinsic", 100);
      vins_path_pub_ = vins.advertise<nav_msgs::Path>("path", 10);
      vins_cloud_pub_ = vins.advertise<sensor_msgs::PointCloud>("point_cloud", 10);
      vins_image_pub_ = vins.advertise<sensor_msgs::Image>("image_track", 10);
      ROS_INFO("e2vins_estimator: also publishing %s/{odometry,imu_propagate,camera_pose,extrinsic,path,point_cloud,"
               "image_track}",
               vins.getNamespace().c_str());
    }
    use_imu_ = config.use_imu;
    if (use_imu_)
      imu_sub_ = nh.subscribe(config.imu_topic, 2000, &EstimatorNode::onImu, this, ros::TransportHints().tcpNoDelay());
    feature_sub_ = pnh.subscribe("feature", 100, &EstimatorNode::onFeatures, this);
    if (config.hasEvents() && config.dynamicity_mode == DynamicityMode::kEvents)
      map_sub_ = pnh.subscribe("dynamicity", 30, &EstimatorNode::onDynamicity, this);
    image_sub_ = nh.subscribe(config.image0_topic, 10, &EstimatorNode::onImage, this);
    path_.header.frame_id = world_frame_;
    ROS_INFO("e2vins_estimator: mode %s, imu %s, writing to %s", toString(config.dynamicity_mode),
             config.imu_topic.c_str(), outputs_->dir().c_str());
  }

  ~EstimatorNode() { outputs_->flush(); }

 private:
  static PipelineOptions backHalfOptions() {
    PipelineOptions options;
    options.run_front_ends = false;
    options.imu_rate_state = true;
    return options;
  }

  void onImu(const sensor_msgs::ImuConstPtr& msg) {
    const ImuSample sample = imuSampleFromMessage(*msg);
    pipeline_.addImu(sample);
    last_imu_t_ = std::max(last_imu_t_, sample.t);
    processReady();
    publishImuRateState();
  }

  // Between frames the newest solved state carried on by each IMU sample, as
  // VINS-Fusion's imu_propagate: for control loops faster than the camera.
  void publishImuRateState() {
    TimedPose pose;
    Eigen::Vector3d velocity;
    if (!pipeline_.takeImuRateState(&pose, &velocity) || !pose.p.allFinite() || !velocity.allFinite()) return;
    ros::Time stamp;
    stamp.fromSec(pose.t);
    imu_propagate_pub_.publish(odometry_msg::toMsg(pose, velocity, stamp, world_frame_, body_frame_));
    if (vins_imu_propagate_pub_)
      vins_imu_propagate_pub_.publish(odometry_msg::toMsg(pose, velocity, stamp, world_frame_, world_frame_));
  }

  void onFeatures(const sensor_msgs::PointCloudConstPtr& msg) {
    FeatureFrame frame;
    std::string error;
    if (!feature_msg::fromMsg(*msg, &frame, &error)) {
      pipeline_.countDrop("features_malformed");
      ROS_WARN_THROTTLE(kWarnPeriod, "e2vins_estimator: %s (dropped)", error.c_str());
      return;
    }
    pending_.push_back({std::move(frame), msg->header.stamp});
    processReady();
  }

  void onDynamicity(const sensor_msgs::ImageConstPtr& msg) {
    if (msg->encoding != "mono16" || static_cast<int>(msg->width) != config_.image_width ||
        static_cast<int>(msg->height) != config_.image_height) {
      pipeline_.countDrop("dynamicity_wrong_format");
      ROS_WARN_THROTTLE(kWarnPeriod, "e2vins_estimator: dynamicity map %ux%u %s dropped (expected %dx%d mono16)",
                        msg->width, msg->height, msg->encoding.c_str(), config_.image_width, config_.image_height);
      return;
    }
    std::string buffer_error;
    cv::Mat map;
    try {
      if (!image_msg::bufferIsConsistent(*msg, &buffer_error)) throw std::runtime_error(buffer_error);
      cv_bridge::toCvShare(msg)->image.convertTo(map, CV_32F, 1.0 / 65535.0);
    } catch (const std::exception& e) {
      pipeline_.countDrop("dynamicity_unreadable");
      ROS_WARN_THROTTLE(kWarnPeriod, "e2vins_estimator: dynamicity map dropped: %s", e.what());
      return;
    }
    maps_.push_back({msg->header.stamp.toSec(), map});
    while (maps_.size() > 30) maps_.pop_front();
    processReady();
  }

  // Only the backdrop of the feature-weights image: decoded only while
  // somebody watches that image.
  void onImage(const sensor_msgs::ImageConstPtr& msg) {
    if (!weightsWatched()) return;
    std::string buffer_error;
    if (!image_msg::bufferIsConsistent(*msg, &buffer_error)) return;
    try {
      images_.push_back({msg->header.stamp.toSec(), toGrayscale(msg->encoding, cv_bridge::toCvShare(msg)->image).clone()});
    } catch (const std::exception&) {
      return;  // the tracker node reports bad images; here it is only a backdrop
    }
    while (images_.size() > 10) images_.pop_front();
  }

  bool weightsWatched() const {
    return weights_pub_.getNumSubscribers() > 0 || (vins_image_pub_ && vins_image_pub_.getNumSubscribers() > 0);
  }

  const cv::Mat* mapFor(double t) const {
    for (const auto& m : maps_)
      if (std::abs(m.t - t) < kMapMatchTolerance) return &m.map;
    return nullptr;
  }

  void processReady() {
    while (!pending_.empty()) {
      const FeatureFrame& frame = pending_.front().frame;
      // Without an IMU the newest frame is the clock.
      const double clock = use_imu_ ? last_imu_t_ : pending_.back().frame.t;
      if (clock < frame.t) return;  // IMU must reach the frame first
      const cv::Mat* map = map_sub_ ? mapFor(frame.t) : nullptr;
      if (map_sub_ && !map && clock - frame.t < kMaxMapWait) return;
      const ros::Time stamp = pending_.front().stamp;
      FrameReport report = pipeline_.processFeatures(frame, map);
      pending_.pop_front();
      for (const std::string& line : pipeline_.takeLog()) ROS_WARN("e2vins_estimator: %s", line.c_str());
      publish(report, stamp);
    }
  }

  // `stamp` is the feature message's own stamp: outputs carry the frame's
  // exact time (report.t went through double seconds).
  void publish(const FrameReport& report, const ros::Time& stamp) {
    if (!report.pose_valid) return;
    outputs_->writeVio(static_cast<int64_t>(stamp.toNSec()), report.pose, report.velocity);
    const nav_msgs::Odometry odometry =
        odometry_msg::toMsg(report.pose, report.velocity, stamp, world_frame_, body_frame_);
    odometry_pub_.publish(odometry);
    // VINS-Fusion labels its odometry world -> world: twist in the world frame.
    if (vins_odometry_pub_)
      vins_odometry_pub_.publish(odometry_msg::toMsg(report.pose, report.velocity, stamp, world_frame_, world_frame_));

    geometry_msgs::PoseStamped pose;
    pose.header = odometry.header;
    pose.pose = odometry.pose.pose;
    path_.header.stamp = stamp;
    path_.poses.push_back(pose);
    path_pub_.publish(path_);
    if (vins_path_pub_) vins_path_pub_.publish(path_);

    tf_broadcaster_.sendTransform(transformOf(odometry.pose.pose, stamp, world_frame_, body_frame_));
    publishCamera(report, stamp);

    sensor_msgs::PointCloud cloud;
    cloud.header = odometry.header;
    for (const Eigen::Vector3d& point : pipeline_.landmarks()) {
      geometry_msgs::Point32 p;
      p.x = point.x();
      p.y = point.y();
      p.z = point.z();
      cloud.points.push_back(p);
    }
    cloud_pub_.publish(cloud);
    if (vins_cloud_pub_) vins_cloud_pub_.publish(cloud);

    if (weightsWatched()) {
      cv::Mat backdrop;
      for (const auto& image : images_)
        if (std::abs(image.t - report.t) < kMapMatchTolerance) backdrop = image.map;
      if (backdrop.empty()) backdrop = cv::Mat::zeros(config_.image_height, config_.image_width, CV_8UC1);
      cv_bridge::CvImage out(odometry.header, "bgr8", drawFeatureWeights(backdrop, report.weights));
      const sensor_msgs::ImagePtr image = out.toImageMsg();
      weights_pub_.publish(image);
      if (vins_image_pub_) vins_image_pub_.publish(image);
    }
    ROS_INFO_THROTTLE(1.0, "e2vins_estimator: t %.3f features %zu, sum w %.1f, rounds %d, solve %.1f ms", report.t,
              report.features, report.weight_sum, report.alternating_rounds, report.timing.solve_ms);
    if (++frames_ % 20 == 0) outputs_->flush();
  }

  // The camera's pose (pose only: no twist) and the extrinsic in use, as
  // VINS-Fusion's camera_pose and extrinsic, and the tf body -> camera.
  void publishCamera(const FrameReport& report, const ros::Time& stamp) {
    const Eigen::Vector3d no_twist = Eigen::Vector3d::Zero();
    const TimedPose camera = odometry_msg::cameraPose(report.pose, report.body_T_cam0);
    const TimedPose extrinsic = odometry_msg::extrinsicPose(report.t, report.body_T_cam0);
    const nav_msgs::Odometry camera_msg = odometry_msg::toMsg(camera, no_twist, stamp, world_frame_, camera_frame_);
    const nav_msgs::Odometry extrinsic_msg =
        odometry_msg::toMsg(extrinsic, no_twist, stamp, body_frame_, camera_frame_);
    camera_pose_pub_.publish(camera_msg);
    extrinsic_pub_.publish(extrinsic_msg);
    // VINS-Fusion labels both with its world frame only.
    if (vins_camera_pose_pub_)
      vins_camera_pose_pub_.publish(odometry_msg::toMsg(camera, no_twist, stamp, world_frame_, world_frame_));
    if (vins_extrinsic_pub_)
      vins_extrinsic_pub_.publish(odometry_msg::toMsg(extrinsic, no_twist, stamp, world_frame_, world_frame_));
    tf_broadcaster_.sendTransform(transformOf(extrinsic_msg.pose.pose, stamp, body_frame_, camera_frame_));
  }

  static geometry_msgs::TransformStamped transformOf(const geometry_msgs::Pose& pose, const ros::Time& stamp,
                                                     const std::string& parent, const std::string& child) {
    geometry_msgs::TransformStamped transform;
    transform.header.stamp = stamp;
    transform.header.frame_id = parent;
    transform.child_frame_id = child;
    transform.transform.translation.x = pose.position.x;
    transform.transform.translation.y = pose.position.y;
    transform.transform.translation.z = pose.position.z;
    transform.transform.rotation = pose.orientation;
    return transform;
  }

  struct TimedMap {
    double t;
    cv::Mat map;  // dynamicity (CV_32F) or, for images_, the gray frame
  };
  Config config_;
  std::unique_ptr<RunOutputs> outputs_;
  Pipeline pipeline_;
  std::string world_frame_, body_frame_, camera_frame_;
  ros::Publisher odometry_pub_, imu_propagate_pub_, camera_pose_pub_, extrinsic_pub_, path_pub_, cloud_pub_,
      weights_pub_;
  // With ~vins_topics only (empty publishers otherwise).
  ros::Publisher vins_odometry_pub_, vins_imu_propagate_pub_, vins_camera_pose_pub_, vins_extrinsic_pub_,
      vins_path_pub_, vins_cloud_pub_, vins_image_pub_;
  ros::Subscriber imu_sub_, feature_sub_, map_sub_, image_sub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  struct PendingFrame {
    FeatureFrame frame;
    ros::Time stamp;
  };
  std::deque<PendingFrame> pending_;
  std::deque<TimedMap> maps_, images_;
  nav_msgs::Path path_;
  double last_imu_t_ = -1.0;
  bool use_imu_ = true;
  size_t frames_ = 0;
};

}  // namespace
}  // namespace e2vins

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv, argv + argc);  // before ros::init removes the remappings
  ros::init(argc, argv, "e2vins_estimator");
  ros::NodeHandle nh, pnh("~");
  e2vins::Config config;
  if (!e2vins::loadNodeConfig(pnh, "e2vins_estimator", args, &config)) return 1;
  if (const std::string reason = e2vins::unsupportedConfigReason(config); !reason.empty()) {
    ROS_FATAL("e2vins_estimator: %s", reason.c_str());
    return 1;
  }
  std::string mode;
  if (pnh.getParam("mode", mode) && !e2vins::parseDynamicityMode(mode, &config.dynamicity_mode)) {
    ROS_FATAL("e2vins_estimator: ~mode: expected off, residual or events, got '%s'", mode.c_str());
    return 1;
  }
  // A config written on another machine names a folder that is not ours:
  // write elsewhere and say where, rather than not run.
  std::unique_ptr<e2vins::RunOutputs> outputs;
  try {
    std::string fallback_note;
    outputs = e2vins::openRunOutputsWithFallback(config.output_path, e2vins::defaultOutputFallbacks(), &fallback_note);
    if (!fallback_note.empty()) ROS_WARN("e2vins_estimator: %s", fallback_note.c_str());
  } catch (const std::exception& e) {
    ROS_FATAL("e2vins_estimator: %s", e.what());
    return 1;
  }
  try {
    e2vins::EstimatorNode node(nh, pnh, config, std::move(outputs));
    ros::spin();
  } catch (const std::exception& e) {  // e.g. a config the pipeline cannot run
    ROS_FATAL("e2vins_estimator: %s", e.what());
    return 1;
  }
  return 0;
}
