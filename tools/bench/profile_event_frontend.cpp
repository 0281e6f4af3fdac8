// e2vins_profile_event_frontend: per-stage CPU time of the event front end
// per frame on a recorded sequence, one core (this thread's CPU clock).
//   e2vins_profile_event_frontend --seq DIR [--duration S] [--hint none|median]
//                                 [--compare-bin-dt S]
// Reads DIR/config/e2vins.yaml and DIR/sequence.bag; feeds the IMU and the
// event packets to an EventFrontend and processes every image time once the
// IMU and the events have reached it, as the offline runner does. Prints per
// frame: decode (wire format to events), buffer (sanitizing and storing),
// motion (bin rotations, camera motions, ego displacement), accumulation
// (per-event warp and votes), D map (time variance, evidence density,
// smoothing, dynamicity), and the accumulation's events per second.
// --hint median (default) sets a constant motion hint so translation is
// compensated too, as in the estimator's steady state. --compare-bin-dt runs
// a second front end with that time slice per rotation (default 0.5 ms) on
// the same data and prints its accumulation time and how far its D map is
// from the default's (max and mean |dD| over all pixels of all frames).
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

#include "e2vins/common/config.h"
#include "e2vins/event_frontend/event_codec.h"
#include "e2vins/event_frontend/event_frontend.h"

namespace {

double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct StageTotals {
  double decode = 0.0, buffer = 0.0, motion = 0.0, accumulation = 0.0, dynamicity = 0.0;
  double events_decoded = 0.0, events_in_windows = 0.0;
  size_t frames = 0;
};

int usage() {
  std::cerr << "usage: e2vins_profile_event_frontend --seq DIR [--duration S] [--hint none|median] "
               "[--compare-bin-dt S]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace e2vins;
  std::string seq, hint = "median";
  double duration = 1e9, compare_bin_dt = 0.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) return usage();
    if (arg == "--seq") seq = argv[++i];
    else if (arg == "--duration") duration = std::atof(argv[++i]);
    else if (arg == "--hint") hint = argv[++i];
    else if (arg == "--compare-bin-dt") compare_bin_dt = std::atof(argv[++i]);
    else return usage();
  }
  if (seq.empty() || (hint != "none" && hint != "median")) return usage();

  const Config config = loadConfig(seq + "/config/e2vins.yaml");
  if (config.event_topic.empty()) {
    std::cerr << "e2vins_profile_event_frontend: " << seq << " has no event topic\n";
    return 1;
  }
  EventFrontend frontend(config);
  EventFrontendParams other_params;
  other_params.bin_dt = compare_bin_dt > 0.0 ? compare_bin_dt : other_params.bin_dt;
  EventFrontend other(config, other_params);
  const bool compare = compare_bin_dt > 0.0;
  if (hint == "median") {
    frontend.setMotionHint(Eigen::Vector3d(1.0, 0.0, 0.0), 5.0);
    other.setMotionHint(Eigen::Vector3d(1.0, 0.0, 0.0), 5.0);
  }
  double other_accumulation = 0.0, max_d_difference = 0.0, sum_d_difference = 0.0, d_pixels = 0.0;

  rosbag::Bag bag;
  bag.open(seq + "/sequence.bag", rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery({config.imu_topic, config.image0_topic, config.event_topic}));
  std::vector<uint8_t> raw;
  EventPacket packet;
  std::deque<double> pending_frames;
  double last_imu_t = -1e300, last_event_t = -1e300, first_t = -1.0;
  StageTotals total;
  for (const rosbag::MessageInstance& m : view) {
    const double bag_t = m.getTime().toSec();
    if (first_t < 0.0) first_t = bag_t;
    if (bag_t - first_t > duration) break;
    const std::string& topic = m.getTopic();
    if (topic == config.imu_topic) {
      const auto imu = m.instantiate<sensor_msgs::Imu>();
      if (!imu) continue;
      ImuSample sample;
      sample.t = imu->header.stamp.toSec();
      sample.acc = {imu->linear_acceleration.x, imu->linear_acceleration.y, imu->linear_acceleration.z};
      sample.gyr = {imu->angular_velocity.x, imu->angular_velocity.y, imu->angular_velocity.z};
      frontend.addImu(sample);
      if (compare) other.addImu(sample);
      last_imu_t = std::max(last_imu_t, sample.t);
    } else if (topic == config.image0_topic) {
      const auto image = m.instantiate<sensor_msgs::Image>();
      if (image) pending_frames.push_back(image->header.stamp.toSec());
    } else if (topic == config.event_topic) {
      raw.resize(m.size());
      ros::serialization::OStream stream(raw.data(), raw.size());
      m.write(stream);
      std::string error;
      const double cpu_start = threadCpuSeconds();
      const bool decoded = decodeEventPacket(raw.data(), raw.size(), &packet, &error);
      const double cpu_decoded = threadCpuSeconds();
      if (!decoded) continue;
      frontend.addEvents(packet.events);
      total.buffer += threadCpuSeconds() - cpu_decoded;
      total.decode += cpu_decoded - cpu_start;
      if (compare) other.addEvents(packet.events);
      total.events_decoded += static_cast<double>(packet.events.size());
      if (!packet.events.empty()) last_event_t = std::max(last_event_t, packet.events.back().t);
    }
    while (!pending_frames.empty() && pending_frames.front() <= last_imu_t &&
           pending_frames.front() <= last_event_t) {
      const EventFrontendResult result = frontend.process(pending_frames.front());
      if (compare) {
        const EventFrontendResult variant = other.process(pending_frames.front());
        other_accumulation += variant.cpu_time.accumulation;
        cv::Mat difference;
        cv::absdiff(result.dynamicity, variant.dynamicity, difference);
        double max_here = 0.0;
        cv::minMaxLoc(difference, nullptr, &max_here);
        max_d_difference = std::max(max_d_difference, max_here);
        sum_d_difference += cv::sum(difference)[0];
        d_pixels += static_cast<double>(difference.total());
      }
      pending_frames.pop_front();
      total.motion += result.cpu_time.motion;
      total.accumulation += result.cpu_time.accumulation;
      total.dynamicity += result.cpu_time.dynamicity;
      total.events_in_windows += static_cast<double>(result.events_in_window);
      ++total.frames;
    }
  }
  if (total.frames == 0) {
    std::cerr << "e2vins_profile_event_frontend: no frame processed\n";
    return 1;
  }
  const double n = static_cast<double>(total.frames);
  const int w = frontend.buffer().width(), h = frontend.buffer().height();
  std::printf("%dx%d, %zu frames, %.0f events per window, %.0f events decoded per frame (hint %s)\n", w, h,
              total.frames, total.events_in_windows / n, total.events_decoded / n, hint.c_str());
  std::printf("ms CPU per frame: decode %.3f  buffer %.3f  motion %.3f  accumulation %.3f  D map %.3f  total %.3f\n",
              1e3 * total.decode / n, 1e3 * total.buffer / n, 1e3 * total.motion / n,
              1e3 * total.accumulation / n, 1e3 * total.dynamicity / n,
              1e3 * (total.decode + total.buffer + total.motion + total.accumulation + total.dynamicity) / n);
  std::printf("accumulation: %.1f Mev/s; decode + buffer: %.1f Mev/s\n",
              total.events_in_windows / total.accumulation / 1e6,
              total.events_decoded / (total.decode + total.buffer) / 1e6);
  if (compare)
    std::printf("bin_dt %.2f ms instead of %.2f: accumulation %.3f ms per frame (%.2f of the default's), "
                "D map max |dD| %.4f, mean |dD| %.6f\n",
                1e3 * compare_bin_dt, 1e3 * frontend.params().bin_dt, 1e3 * other_accumulation / n,
                other_accumulation / total.accumulation, max_d_difference, sum_d_difference / d_pixels);
  return 0;
}
