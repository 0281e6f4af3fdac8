// e2vins_dynamicity_auc: scores the event front end's dynamicity map on a
// simulator sequence folder with the TRUE motion, separating front-end
// quality from estimator quality.
//   e2vins_dynamicity_auc --seq DIR [--hint none|median|planes|tracks|tracks-median]
//                         [--start S] [--dump DIR] [--legacy] [--smoothing A] [--spread F]
//                         [--radius R] [--gain G] [--offset O] [--no-translation]
// Reads DIR/config/e2vins.yaml, DIR/sequence.bag, DIR/groundtruth.txt,
// DIR/masks/<t ns>.png and prints the ROC AUC of D against the masks, then the
// front end's CPU time per frame.
// Hints: none = rotation only; median = true velocity + median depth of the
// street-plane model; planes = per-pixel plane-model depth; tracks = depth of
// KLT tracks triangulated with the true poses (what the estimator provides);
// tracks-median = their median only. --dump DIR writes D as <t ns>.png (as
// e2vins_offline --dump-dynamicity does), raw_<t ns>.f32 planes for offline
// analysis and a count/T/D/mask panel every 20 frames. --legacy and the
// other tuning flags override EventFrontendParams for comparisons.
#include <cmath>
#include <ctime>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include <cv_bridge/cv_bridge.h>
#include <opencv2/imgcodecs.hpp>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

#include "e2vins/common/config.h"
#include "e2vins/event_frontend/event_codec.h"
#include "e2vins/event_frontend/event_frontend.h"
#include "e2vins/feature_tracker/feature_tracker.h"
#include "e2vins/feature_tracker/grayscale.h"
#include "imu_msg.h"
#include "mask_auc.h"
#include "sequence_truth.h"

namespace fs = std::filesystem;
using namespace e2vins;

namespace {

enum class Hint { kNone, kMedian, kPlanes, kTracks, kTracksMedian };

struct Options {
  std::string seq, dump;
  Hint hint = Hint::kTracks;
  double start = 0.0;  // s after the first frame before frames are scored
  EventFrontendParams params;
};

// The map as it was before the spatial and temporal refinements, the
// baseline for comparison: per-pixel metric only.
EventFrontendParams legacyParams() {
  EventFrontendParams p;
  p.temporal_smoothing = 0.0;
  p.dynamicity.smooth_radius = 3;
  p.dynamicity.gain = 8.0;
  p.dynamicity.offset = 0.6;
  p.dynamicity.spread = 0.0;
  return p;
}

bool parseHint(const std::string& s, Hint* hint) {
  static const std::map<std::string, Hint> names = {{"none", Hint::kNone},
                                                    {"median", Hint::kMedian},
                                                    {"planes", Hint::kPlanes},
                                                    {"tracks", Hint::kTracks},
                                                    {"tracks-median", Hint::kTracksMedian}};
  const auto it = names.find(s);
  if (it == names.end()) return false;
  *hint = it->second;
  return true;
}

// Rays of one track in the world; triangulated by the least-squares
// intersection of rays once the parallax angle is large enough.
struct TrackRays {
  std::vector<Eigen::Vector3d> centres, directions;
};

bool triangulate(const TrackRays& rays, Eigen::Vector3d* point) {
  if (rays.centres.size() < 2) return false;
  if (rays.directions.front().dot(rays.directions.back()) > std::cos(1.0 * M_PI / 180.0)) return false;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < rays.centres.size(); ++i) {
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - rays.directions[i] * rays.directions[i].transpose();
    A += P;
    b += P * rays.centres[i];
  }
  *point = A.ldlt().solve(b);
  return point->allFinite();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Masks by their time stamp in ns (file names <t ns>.png).
std::map<long long, std::string> listMasks(const std::string& dir) {
  std::map<long long, std::string> masks;
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": mask folder not found");
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string stem = entry.path().stem().string();
    if (entry.path().extension() != ".png" || stem.empty() ||
        stem.find_first_not_of("0123456789") != std::string::npos)
      continue;
    masks[std::stoll(stem)] = entry.path().string();
  }
  return masks;
}

// The mask within 1 ms of t_ns (as tools/evaluate matches), or "".
std::string nearestMask(const std::map<long long, std::string>& masks, long long t_ns) {
  const long long tolerance = 1000000;
  auto it = masks.lower_bound(t_ns - tolerance);
  std::string best;
  long long best_d = tolerance + 1;
  for (; it != masks.end() && it->first <= t_ns + tolerance; ++it) {
    const long long d = std::llabs(it->first - t_ns);
    if (d < best_d) {
      best_d = d;
      best = it->second;
    }
  }
  return best;
}

// Count (log-scaled), mean time, D and the mask side by side, for looking.
void writeDebugPanel(const std::string& path, const EventFrontendResult& result, const cv::Mat& mask) {
  cv::Mat count, time, dyn, log_count;
  cv::log(result.count + 1.0f, log_count);
  double max_log = 1.0;
  cv::minMaxLoc(log_count, nullptr, &max_log);
  log_count.convertTo(count, CV_8U, 255.0 / std::max(1e-6, max_log));
  result.mean_time.convertTo(time, CV_8U, 255.0);
  result.dynamicity.convertTo(dyn, CV_8U, 255.0);
  cv::Mat top, bottom, panel;
  cv::hconcat(count, time, top);
  cv::hconcat(dyn, mask, bottom);
  cv::vconcat(top, bottom, panel);
  cv::imwrite(path, panel);
}

// Raw float planes (count, mean time, mask) for offline analysis: int32 w, h, then
// w*h float32 count, w*h float32 mean time, w*h uint8 mask, w*h float32 ego displacement.
void writeRaw(const std::string& path, const EventFrontendResult& result, const cv::Mat& mask) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return;
  const int32_t size[2] = {result.count.cols, result.count.rows};
  std::fwrite(size, sizeof(size), 1, f);
  const cv::Mat c = result.count.clone(), t = result.mean_time.clone(), m = mask.clone();
  std::fwrite(c.ptr<float>(), sizeof(float), c.total(), f);
  std::fwrite(t.ptr<float>(), sizeof(float), t.total(), f);
  std::fwrite(m.ptr<uint8_t>(), 1, m.total(), f);
  cv::Mat e = result.ego_displacement.empty() ? cv::Mat::zeros(m.size(), CV_32F) : result.ego_displacement.clone();
  std::fwrite(e.ptr<float>(), sizeof(float), e.total(), f);
  std::fclose(f);
}

double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct PendingFrame {
  double t;
  cv::Mat gray;
};

int run(const Options& options) {
  const Config config = loadConfig(options.seq + "/config/e2vins.yaml");
  const PoseTruth truth(options.seq + "/groundtruth.txt");
  const StreetPlanes planes = readStreetPlanes(options.seq + "/meta.json");
  EventFrontend frontend(config, options.params);
  const CameraModel& camera = *config.cameras.at(0).model;
  const Eigen::Matrix4d body_T_cam = config.cameras.at(0).body_T_cam;
  const bool use_tracks = options.hint == Hint::kTracks || options.hint == Hint::kTracksMedian;
  std::unique_ptr<FeatureTracker> tracker;
  if (use_tracks) tracker = std::make_unique<FeatureTracker>(config, 0);
  std::unordered_map<int64_t, TrackRays> tracks;
  if (!options.dump.empty()) fs::create_directories(options.dump);

  rosbag::Bag bag;
  bag.open(options.seq + "/sequence.bag", rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery({config.imu_topic, config.image0_topic, config.event_topic}));

  const std::map<long long, std::string> masks = listMasks(options.seq + "/masks");
  MaskAuc auc;
  double process_cpu = 0.0;
  size_t events_processed = 0;
  size_t frames = 0, scored = 0, missing_masks = 0;
  double first_t = -1.0, last_imu_t = -1e300, last_event_t = -1e300;
  std::deque<PendingFrame> pending;
  std::vector<uint8_t> buffer;
  EventPacket packet;
  EventMessageDecoder event_decoder;

  auto processFrame = [&](const PendingFrame& frame) {
    const double t = frame.t;
    ++frames;
    if (first_t < 0) first_t = t;
    const TimedPose body = truth.at(t);
    const Eigen::Vector3d velocity = truth.bodyVelocity(t);
    std::vector<FeatureDepth> depths;
    if (use_tracks) {
      const FeatureFrame features = tracker->track(t, frame.gray);
      const Eigen::Matrix3d R_wc = body.q.toRotationMatrix() * body_T_cam.topLeftCorner<3, 3>();
      const Eigen::Vector3d p_wc = body.p + body.q * body_T_cam.topRightCorner<3, 1>();
      std::unordered_map<int64_t, TrackRays> alive;
      for (const FeatureObservation& f : features.features) {
        TrackRays& rays = tracks[f.id];
        rays.centres.push_back(p_wc);
        rays.directions.push_back((R_wc * Eigen::Vector3d(f.x, f.y, 1.0)).normalized());
        Eigen::Vector3d X;
        if (triangulate(rays, &X)) {
          const double z = (R_wc.transpose() * (X - p_wc)).z();
          if (z > 0.3 && z < 200.0) depths.push_back({f.u, f.v, z});
        }
        alive[f.id] = std::move(rays);
      }
      tracks.swap(alive);
    }
    switch (options.hint) {
      case Hint::kNone:
        frontend.clearMotionHint();
        break;
      case Hint::kMedian:
      case Hint::kPlanes: {
        const std::vector<FeatureDepth> samples = planeDepthSamples(camera, body_T_cam, body, planes, 8);
        std::vector<double> z;
        for (const FeatureDepth& s : samples) z.push_back(s.depth);
        if (options.hint == Hint::kMedian) frontend.setMotionHint(velocity, median(z));
        else frontend.setMotionHint(velocity, median(z), samples);
        break;
      }
      case Hint::kTracks:
      case Hint::kTracksMedian: {
        std::vector<double> z;
        for (const FeatureDepth& d : depths) z.push_back(d.depth);
        if (z.size() < 5) frontend.clearMotionHint();
        else if (options.hint == Hint::kTracksMedian) frontend.setMotionHint(velocity, median(z));
        else frontend.setMotionHint(velocity, median(z), depths);
        break;
      }
    }
    const double cpu_start = threadCpuSeconds();
    const EventFrontendResult result = frontend.process(t);
    process_cpu += threadCpuSeconds() - cpu_start;
    events_processed += result.events_in_window;
    if (!result.enough_events || t - first_t < options.start) return;
    const long long ns = std::llround(t * 1e9);
    const std::string mask_path = nearestMask(masks, ns);
    const cv::Mat mask = mask_path.empty() ? cv::Mat() : cv::imread(mask_path, cv::IMREAD_GRAYSCALE);
    if (mask.empty()) {
      ++missing_masks;
      return;
    }
    auc.add(result.dynamicity, mask);
    ++scored;
    if (!options.dump.empty()) {
      cv::Mat d16;
      result.dynamicity.convertTo(d16, CV_16U, 65535.0);
      cv::imwrite(options.dump + "/" + std::to_string(ns) + ".png", d16);
      writeRaw(options.dump + "/raw_" + std::to_string(ns) + ".f32", result, mask);
      if (scored % 20 == 0) writeDebugPanel(options.dump + "/panel_" + std::to_string(ns) + ".png", result, mask);
    }
  };

  for (const rosbag::MessageInstance& m : view) {
    const std::string& topic = m.getTopic();
    if (topic == config.imu_topic) {
      const auto imu = m.instantiate<sensor_msgs::Imu>();
      if (!imu) continue;
      const ImuSample sample = imuSampleFromMessage(*imu);
      frontend.addImu(sample);
      last_imu_t = std::max(last_imu_t, sample.t);
    } else if (topic == config.image0_topic) {
      const auto image = m.instantiate<sensor_msgs::Image>();
      if (!image) continue;
      PendingFrame frame{image->header.stamp.toSec(), cv::Mat()};
      if (use_tracks) frame.gray = toGrayscale(image->encoding, cv_bridge::toCvShare(image)->image).clone();
      pending.push_back(std::move(frame));
    } else if (topic == config.event_topic) {
      EventMessageKind kind;
      std::string error;
      if (!recognizeEventArrayType(m.getDataType(), m.getMD5Sum(), &kind, &error)) {
        std::cerr << "e2vins_dynamicity_auc: " << error << "\n";
        return 1;
      }
      buffer.resize(m.size());
      ros::serialization::OStream stream(buffer.data(), buffer.size());
      m.write(stream);
      if (!event_decoder.decode(kind, buffer.data(), buffer.size(), &packet, &error)) continue;
      frontend.addEvents(packet.events);
      if (!packet.events.empty()) last_event_t = std::max(last_event_t, packet.events.back().t);
    }
    while (!pending.empty() && pending.front().t <= last_imu_t && pending.front().t <= last_event_t) {
      processFrame(pending.front());
      pending.pop_front();
    }
  }
  std::printf("dynamicity_auc: %.4f  (%s, %zu frames scored of %zu, %llu moving px, %llu static px%s)\n",
              auc.auc(), options.seq.c_str(), scored, frames, static_cast<unsigned long long>(auc.positives()),
              static_cast<unsigned long long>(auc.negatives()),
              missing_masks ? (", " + std::to_string(missing_masks) + " without mask").c_str() : "");
  std::printf("D > 0.5: %.1f %% of moving px, %.1f %% of static px\n", 100.0 * auc.fractionAbove(0.5, true),
              100.0 * auc.fractionAbove(0.5, false));
  std::printf("front end: %.2f ms CPU per frame, %.1f Mev/s including the maps\n",
              frames ? 1e3 * process_cpu / frames : 0.0, process_cpu > 0 ? events_processed / process_cpu / 1e6 : 0.0);
  return scored > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--seq" && has_value) options.seq = argv[++i];
    else if (arg == "--dump" && has_value) options.dump = argv[++i];
    else if (arg == "--start" && has_value) options.start = std::atof(argv[++i]);
    else if (arg == "--legacy") options.params = legacyParams();
    else if (arg == "--smoothing" && has_value) options.params.temporal_smoothing = std::atof(argv[++i]);
    else if (arg == "--spread" && has_value) options.params.dynamicity.spread = std::atof(argv[++i]);
    else if (arg == "--radius" && has_value) options.params.dynamicity.smooth_radius = std::atoi(argv[++i]);
    else if (arg == "--gain" && has_value) options.params.dynamicity.gain = std::atof(argv[++i]);
    else if (arg == "--offset" && has_value) options.params.dynamicity.offset = std::atof(argv[++i]);
    else if (arg == "--no-translation") options.params.compensate_translation = false;
    else if (arg == "--hint" && has_value) {
      if (!parseHint(argv[++i], &options.hint)) {
        std::cerr << "e2vins_dynamicity_auc: --hint: expected none|median|planes|tracks|tracks-median, got "
                  << argv[i] << "\n";
        return 2;
      }
    } else {
      std::cerr << "usage: e2vins_dynamicity_auc --seq DIR [--hint none|median|planes|tracks|tracks-median] "
                   "[--start S] [--dump DIR]\n"
                   "       [--legacy] [--smoothing A] [--spread F] [--radius R] [--gain G] [--offset O] "
                   "[--no-translation]\n";
      return 2;
    }
  }
  if (options.seq.empty()) {
    std::cerr << "e2vins_dynamicity_auc: --seq DIR is required\n";
    return 2;
  }
  try {
    return run(options);
  } catch (const std::exception& e) {
    std::cerr << "e2vins_dynamicity_auc: " << e.what() << "\n";
    return 1;
  }
}
