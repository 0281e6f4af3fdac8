// e2vins_sim: writes a simulated sequence (bag + ground truth + masks +
// config; with --stereo also cam1's images) into --out DIR. The ROS part is
// only the bag writing here; the world, sensors and files come from the
// ROS-free e2vins_sim_core.
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include <cv_bridge/cv_bridge.h>
#include <nav_msgs/Odometry.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <topic_tools/shape_shifter.h>

#include "e2vins/event_frontend/event_codec.h"
#include "e2vins/sim/outputs.h"
#include "e2vins/sim/sequence.h"

namespace {

using namespace e2vins;
using namespace e2vins::sim;

ros::Time rosTime(int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(ns));
  return t;
}

class BagSink : public SequenceSink {
 public:
  BagSink(const SequenceGenerator& g, OutputFiles* files, const std::string& bag_path)
      : layout_(g.layout()),
        start_(g.options().start_time),
        td_(g.handheld() ? g.handheld()->clock.td : 0.0),
        files_(files) {
    bag_.open(bag_path, rosbag::bagmode::Write);
    events_.morph(kEventArrayMd5, eventArrayDataType(layout_.event_kind), eventArrayDefinition(layout_.event_kind),
                  "");
  }
  void close() { bag_.close(); }

  void onImu(const ImuSample& s, const BodyState& truth, const Eigen::Vector3d& ba,
             const Eigen::Vector3d& bg) override {
    const ros::Time stamp = rosTime(stampNs(start_, s.t));
    sensor_msgs::Imu msg;
    msg.header.seq = imu_seq_++;
    msg.header.stamp = stamp;
    msg.header.frame_id = "imu";
    msg.orientation_covariance[0] = -1.0;  // no orientation estimate
    msg.angular_velocity.x = s.gyr.x();
    msg.angular_velocity.y = s.gyr.y();
    msg.angular_velocity.z = s.gyr.z();
    msg.linear_acceleration.x = s.acc.x();
    msg.linear_acceleration.y = s.acc.y();
    msg.linear_acceleration.z = s.acc.z();
    bag_.write(layout_.imu_topic, stamp, msg);
    if (!layout_.odometry_topic.empty()) {
      nav_msgs::Odometry odom;
      odom.header.seq = msg.header.seq;
      odom.header.stamp = stamp;
      odom.header.frame_id = "world";
      odom.child_frame_id = "body";
      odom.pose.pose.position.x = truth.p.x();
      odom.pose.pose.position.y = truth.p.y();
      odom.pose.pose.position.z = truth.p.z();
      odom.pose.pose.orientation.x = truth.q.x();
      odom.pose.pose.orientation.y = truth.q.y();
      odom.pose.pose.orientation.z = truth.q.z();
      odom.pose.pose.orientation.w = truth.q.w();
      const Eigen::Vector3d v_body = truth.q.conjugate() * truth.v;  // twist in child frame (ROS convention)
      odom.twist.twist.linear.x = v_body.x();
      odom.twist.twist.linear.y = v_body.y();
      odom.twist.twist.linear.z = v_body.z();
      odom.twist.twist.angular.x = truth.omega.x();
      odom.twist.twist.angular.y = truth.omega.y();
      odom.twist.twist.angular.z = truth.omega.z();
      bag_.write(layout_.odometry_topic, stamp, odom);
    }
    files_->writeImu(truth, ba, bg);
  }

  // Images and masks carry the camera's stamp (the true time in the car profile).
  void onTimedFrame(const FrameTime& time, const cv::Mat& image, const cv::Mat& mask,
                    const RenderOutput& rendered) override {
    onFrame(time.stamp, image, mask, rendered);
  }
  void onTimedRightFrame(const FrameTime& time, const cv::Mat& image, const RenderOutput& rendered) override {
    onRightFrame(time.stamp, image, rendered);
  }

  void onFrame(double stamp, const cv::Mat& image, const cv::Mat& mask, const RenderOutput&) override {
    writeImage(layout_.image_topic, layout_.frame_id, &frame_seq_, stamp, image);
    files_->writeMask(stamp, mask);
  }

  void onRightFrame(double stamp, const cv::Mat& image, const RenderOutput&) override {
    writeImage(layout_.right_image_topic, layout_.right_frame_id, &right_seq_, stamp, image);
  }

  void writeImage(const std::string& topic, const std::string& frame_id, uint32_t* seq, double t,
                  const cv::Mat& image) {
    const ros::Time stamp = rosTime(stampNs(start_, t));
    std_msgs::Header header;
    header.seq = (*seq)++;
    header.stamp = stamp;
    header.frame_id = frame_id;
    bag_.write(topic, stamp, cv_bridge::CvImage(header, "bgr8", image).toImageMsg());
  }

  void onEvents(double t_true_end, const std::vector<Event>& events) override {
    // Events share the camera's clock (a DAVIS stamps both), without the frames' jitter.
    const double t_end = td_ != 0.0 ? t_true_end - td_ : t_true_end;
    EventPacket packet;
    packet.seq = event_seq_++;
    const int64_t end_ns = stampNs(start_, t_end);
    packet.stamp = static_cast<double>(end_ns / 1000000000LL) + (end_ns % 1000000000LL) * 1e-9;
    packet.frame_id = layout_.frame_id;
    packet.width = layout_.camera.width;
    packet.height = layout_.camera.height;
    packet.events.reserve(events.size());
    for (Event e : events) {
      if (td_ != 0.0) e.t -= td_;
      e.t += static_cast<double>(start_);
      packet.events.push_back(e);
    }
    std::vector<uint8_t> bytes = encodeEventPacket(packet);
    ros::serialization::IStream stream(bytes.data(), static_cast<uint32_t>(bytes.size()));
    events_.read(stream);
    bag_.write(layout_.event_topic, rosTime(end_ns), events_);
  }

 private:
  const Layout& layout_;
  int64_t start_;
  double td_;  // camera clock = true clock - td
  OutputFiles* files_;
  rosbag::Bag bag_;
  topic_tools::ShapeShifter events_;
  uint32_t imu_seq_ = 0, frame_seq_ = 0, right_seq_ = 0, event_seq_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  SimOptions options;
  bool help = false;
  std::string error;
  if (!parseSimOptions(argc, argv, &options, &help, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  if (help) {
    std::printf("%s\n", simHelp().c_str());
    return 0;
  }
  try {
    const auto wall0 = std::chrono::steady_clock::now();
    SequenceGenerator generator(options);
    OutputFiles files(options.out_dir, options.start_time);
    const std::string bag_path = (std::filesystem::path(options.out_dir) / "sequence.bag").string();
    BagSink sink(generator, &files, bag_path);
    std::fprintf(stderr, "e2vins_sim: %s/%s seed %llu, %.1f s, %zu moving objects, %d event samples per frame\n",
                 toString(options.layout), toString(options.level), static_cast<unsigned long long>(options.seed),
                 options.duration, generator.scene().agents.size(), generator.substeps());
    if (const HandheldSettings* h = generator.handheld()) {
      std::fprintf(stderr,
                   "e2vins_sim: handheld: %.2f m/s, td %+.1f ms, readout %.1f ms, %.1f %% frames dropped, IMU noise "
                   "stated x%.3g (%s)\n",
                   h->walk.speed, 1e3 * h->clock.td, 1e3 * h->readout, 100.0 * h->clock.drop_rate,
                   h->imu_statement.factor, toString(h->imu_statement.convention));
    }
    size_t events_so_far = 0;
    const SequenceStats stats = generator.run(&sink, [&](double t) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      std::fprintf(stderr, "\re2vins_sim: %6.1f / %.1f s simulated, %.1f s elapsed", t, options.duration, wall);
      (void)events_so_far;
    });
    sink.close();
    files.close();
    writeConfigFiles(options.out_dir, generator);
    writeMetaJson(options.out_dir, generator, stats);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    std::fprintf(stderr,
                 "\ne2vins_sim: wrote %s: %zu frames, %zu IMU samples, %zu events (%.0f ev/s, %.1f %% ON), "
                 "moving pixels %.2f %% mean / %.1f %% max, path %.1f m, %.1f s\n",
                 options.out_dir.c_str(), stats.frames, stats.imu_samples, stats.events,
                 stats.events / options.duration, stats.events ? 100.0 * stats.on_events / stats.events : 0.0,
                 100.0 * stats.mean_mask_fraction, 100.0 * stats.max_mask_fraction, stats.path_length, wall);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "e2vins_sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
