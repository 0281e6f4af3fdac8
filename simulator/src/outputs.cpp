#include "e2vins/sim/outputs.h"

#include <cinttypes>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "e2vins/common/config.h"

namespace e2vins {
namespace sim {

namespace fs = std::filesystem;

int64_t stampNs(int64_t start_time, double t) {
  return start_time * 1000000000LL + static_cast<int64_t>(std::llround(t * 1e9));
}

std::string formatStamp(int64_t ns) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%" PRId64 ".%09" PRId64, static_cast<int64_t>(ns / 1000000000LL),
                static_cast<int64_t>(ns % 1000000000LL));
  return buf;
}

namespace {

void makeDir(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec || !fs::is_directory(p)) {
    throw std::runtime_error(p.string() + ": cannot create directory" + (ec ? ": " + ec.message() : ""));
  }
}

std::FILE* openFile(const fs::path& p) {
  std::FILE* f = std::fopen(p.c_str(), "w");
  if (!f) throw std::runtime_error(p.string() + ": cannot open for writing");
  return f;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

template <typename Vec>
std::string array(const Vec& v) {
  std::string out = "[";
  for (int i = 0; i < v.size(); ++i) out += (i ? ", " : "") + num(v[i]);
  return out + "]";
}

std::string matrixRows(const Eigen::Matrix4d& m) {
  std::string out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out += num(m(r, c)) + (r == 3 && c == 3 ? "" : ", ");
  }
  return out;
}

}  // namespace

OutputFiles::OutputFiles(const std::string& out_dir, int64_t start_time) : dir_(out_dir), start_time_(start_time) {
  makeDir(dir_);
  makeDir(fs::path(dir_) / "masks");
  makeDir(fs::path(dir_) / "config");
  groundtruth_ = openFile(fs::path(dir_) / "groundtruth.txt");
  biases_ = openFile(fs::path(dir_) / "imu_biases.txt");
  std::fprintf(groundtruth_, "# t tx ty tz qx qy qz qw (body/IMU frame in world, z up)\n");
  std::fprintf(biases_, "# t acc_bias_x acc_bias_y acc_bias_z gyr_bias_x gyr_bias_y gyr_bias_z\n");
}

OutputFiles::~OutputFiles() {
  if (groundtruth_) std::fclose(groundtruth_);
  if (biases_) std::fclose(biases_);
}

void OutputFiles::close() {
  const bool ok = (!groundtruth_ || std::fclose(groundtruth_) == 0) & (!biases_ || std::fclose(biases_) == 0);
  groundtruth_ = biases_ = nullptr;
  if (!ok) throw std::runtime_error(dir_ + ": writing groundtruth.txt / imu_biases.txt failed");
}

void OutputFiles::writeImu(const BodyState& s, const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) {
  const std::string t = formatStamp(stampNs(start_time_, s.t));
  std::fprintf(groundtruth_, "%s %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", t.c_str(), s.p.x(), s.p.y(), s.p.z(),
               s.q.x(), s.q.y(), s.q.z(), s.q.w());
  std::fprintf(biases_, "%s %.9f %.9f %.9f %.9f %.9f %.9f\n", t.c_str(), ba.x(), ba.y(), ba.z(), bg.x(), bg.y(),
               bg.z());
}

void OutputFiles::writeMask(double t, const cv::Mat& mask) {
  const fs::path p = fs::path(dir_) / "masks" / (std::to_string(stampNs(start_time_, t)) + ".png");
  if (!cv::imwrite(p.string(), mask)) throw std::runtime_error(p.string() + ": cannot write mask");
}

void writeConfigFiles(const std::string& out_dir, const SequenceGenerator& g) {
  const fs::path dir = fs::path(out_dir) / "config";
  const Layout& l = g.layout();
  const SimOptions& o = g.options();
  const bool stereo = o.stereo;
  writeCameraModel(*g.camera(), l.camera_name, (dir / "cam0.yaml").string());
  if (stereo) writeCameraModel(*g.camera(), l.right_camera_name, (dir / "cam1.yaml").string());
  auto opencvMatrix = [](const Eigen::Isometry3d& t) {
    return "!!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n   data: [" + matrixRows(t.matrix()) + "]\n";
  };
  const Config kDefaults;
  std::ofstream y(dir / "e2vins.yaml");
  if (!y) throw std::runtime_error((dir / "e2vins.yaml").string() + ": cannot open for writing");
  const std::string output = (fs::absolute(fs::path(out_dir)) / "output").lexically_normal().string() + "/";
  // The handheld profile writes what a user would know: the IMU noise off by
  // its factor, td unknown (estimated), the readout only if the user knows it.
  const HandheldSettings* h = g.handheld();
  const ImuNoiseStatement statement = h ? h->imu_statement : ImuNoiseStatement();
  const StatedImuNoise noise = statedImuNoise(o.imu, statement);
  const bool per_sample = statement.convention == ImuNoiseConvention::kPerSample;
  y << "%YAML:1.0\n"
    << "# e2vins_sim " << toString(l.kind) << " / " << toString(o.level) << " / seed " << o.seed
    << (h ? " (handheld): true intrinsics and extrinsic; IMU noise, td and readout as a user states them "
            "(the truth is in meta.json).\n\n"
          : ": true intrinsics, extrinsic and IMU noise of this sequence.\n\n")
    << "imu: 1\nnum_of_cam: " << (stereo ? 2 : 1) << "\n\n"
    << "imu_topic: " << quoted(l.imu_topic) << "\n"
    << "image0_topic: " << quoted(l.image_topic) << "\n"
    << (stereo ? "image1_topic: " + quoted(l.right_image_topic) + "\n" : "")
    << "output_path: " << quoted(output) << "\n\n"
    << "cam0_calib: \"cam0.yaml\"\n"
    << (stereo ? "cam1_calib: \"cam1.yaml\"\n" : "")
    << "image_width: " << l.camera.width << "\nimage_height: " << l.camera.height << "\n\n"
    << "estimate_extrinsic: 0\n"
    << "body_T_cam0: " << opencvMatrix(l.body_T_cam) << (stereo ? "body_T_cam1: " + opencvMatrix(l.body_T_cam1) : "")
    << "\n"
    << "multiple_thread: 1\n\n"
    << "max_cnt: 150\n"
    << "min_dist: " << (l.kind == LayoutKind::kEcmd ? 20 : 30) << "\n"
    << "freq: 10\nF_threshold: 1.0\nshow_track: 1\nflow_back: 1\n\n"
    << "max_solver_time: 0.04\nmax_num_iterations: 8\nkeyframe_parallax: 10.0\n\n"
    << "acc_n: " << num(noise.acc_n) << "\ngyr_n: " << num(noise.gyr_n) << "\nacc_w: " << num(noise.acc_w)
    << "\ngyr_w: " << num(noise.gyr_w) << "\ng_norm: " << num(o.imu.g_norm)
    << (per_sample ? "\n# VINS-Fusion's per-sample values at the nominal IMU rate (densities: continuous)"
                   : "\n# densities, as the simulator draws them (VINS-Fusion's per-sample values: per_sample)")
    << "\nimu_noise_convention: " << toString(statement.convention) << "\n\n"
    << (h ? "estimate_td: 1\ntd: 0.0\n\n" : "estimate_td: 0\ntd: 0.0\n\n")
    << (h && h->readout > 0.0 && h->rolling_shutter_known
            ? "rolling_shutter: 1\nrolling_shutter_tr: " + num(h->readout) + "\n\n"
            : std::string())
    << "event_topic: " << quoted(o.events ? l.event_topic : "") << "\n"
    // The method's keys at the library defaults, so that the two never drift apart.
    << "event_window: " << num(kDefaults.event_window) << "\nevent_momentum: " << num(kDefaults.event_momentum)
    << "\ndyn_mask_thresh: " << num(kDefaults.dyn_mask_thresh) << "\n"
    << "dynamicity_mode: \"events\"\n"
    << "lambda_static: " << num(kDefaults.lambda_static) << "\nlambda_event: " << num(kDefaults.lambda_event)
    << "\nlambda_momentum: " << num(kDefaults.lambda_momentum) << "\n"
    << "alternating_max_iter: " << kDefaults.alternating_max_iter
    << "\nalternating_converge: " << num(kDefaults.alternating_converge) << "\n"
    << "margin_weight_thresh: " << num(kDefaults.margin_weight_thresh)
    << "\nmin_effective_features: " << kDefaults.min_effective_features << "\n\n"
    << "# The frames-to-events converter (synth_* keys) as this sequence's own\n"
    << "# event sensor, so that converted frames mirror the simulated events.\n"
    << "synth_threshold_pos: " << num(o.events_config.threshold_pos)
    << "\nsynth_threshold_neg: " << num(o.events_config.threshold_neg)
    << "\nsynth_threshold_sigma: " << num(o.events_config.threshold_sigma)
    << "\nsynth_refractory_period: " << num(o.events_config.refractory_period)
    << "\nsynth_shot_noise_rate: " << num(o.events_config.shot_noise_rate)
    << "\nsynth_leak_rate: " << num(o.events_config.leak_rate) << "\n";
  if (!y) throw std::runtime_error((dir / "e2vins.yaml").string() + ": write failed");
}

namespace {

// One of the car's standstills, in sequence time.
std::string standstillJson(const TimeWarp& w) {
  return "{\"brake_from\": " + num(w.windowStart()) + ", \"stopped_from\": " + num(w.t_stop) +
         ", \"moving_again\": " + num(w.resumeTime()) + ", \"cruising_from\": " + num(w.windowEnd()) + "}";
}

// What the stop_and_go lead (on the camera's clock, with a drift) adds to its description; nothing for the others.
std::string cameraClockJson(const Agent& a) {
  if (a.drift.amp[0] == 0.0 && a.clock.stops.empty()) return "";
  return ", \"on_camera_clock\": true, \"drift\": {\"amplitude\": " + num(a.drift.amp[0]) +
         ", \"period\": " + num(2.0 * M_PI / a.drift.freq[0]) + ", \"phase\": " + num(a.drift.phase[0]) + "}";
}

std::string handheldJson(const SequenceGenerator& g, const SequenceStats& st) {
  const HandheldSettings& h = *g.handheld();
  const WalkParams& w = h.walk;
  const SensorClock& c = h.clock;
  const ImuNoise& imu = g.options().imu;
  const double deg = 180.0 / M_PI;
  std::ostringstream j;
  j << "{\n    \"walk\": {\"speed\": " << num(w.speed) << ", \"step_frequency\": " << num(w.step_freq)
    << ", \"bob_amplitude\": " << num(w.bob_amp) << ", \"sway_amplitude\": " << num(w.sway_amp)
    << ", \"height\": " << num(w.height) << ", \"pitch_offset_deg\": " << num(w.pitch_offset * deg)
    << ", \"tremor_rms_deg\": " << num(w.tremor_rms * deg) << ",\n      \"standstills\": [";
  for (size_t k = 0; k < w.stops.stops.size(); ++k) {
    const TimeWarp& s = w.stops.stops[k];
    j << (k ? ", " : "") << "{\"slowing_from\": " << num(s.t_stop - s.ramp) << ", \"stopped_from\": "
      << num(s.t_stop) << ", \"moving_again\": " << num(s.resumeTime())
      << ", \"walking_from\": " << num(s.resumeTime() + s.ramp) << "}";
  }
  j << "],\n      \"look_arounds\": [";
  for (size_t k = 0; k < w.turns.size(); ++k) {
    const LookAround& t = w.turns[k];
    j << (k ? ", " : "") << "{\"start\": " << num(t.start) << ", \"angle_deg\": " << num(t.angle * deg)
      << ", \"peak_rate_deg_s\": " << num(t.peakRate() * deg) << ", \"turn_s\": " << num(t.turn)
      << ", \"hold_s\": " << num(t.hold) << "}";
  }
  j << "],\n      \"note\": \"all times true; steps, sway and the forward walk stop at standstills, "
       "look-arounds and tremor go on\"},\n";
  std::string dropped;
  for (const FrameTime& f : frameTimes(c, g.layout().frame_rate, g.options().duration, 0.5 * h.readout)) {
    if (f.dropped) dropped += (dropped.empty() ? "" : ", ") + std::to_string(f.index);
  }
  j << "    \"clock\": {\"td\": " << num(c.td)
    << ", \"td_meaning\": \"VINS-Fusion's: IMU time of a frame = its stamp + td; the camera stamps a frame whose "
       "middle row is exposed at true time t with t - td + jitter; events carry t - td\", \"stamp_jitter_sigma\": "
    << num(c.stamp_jitter) << ", \"drop_rate\": " << num(c.drop_rate)
    << ", \"frame_rate_scale\": " << num(c.rate_scale) << ", \"frame_rate_wobble\": " << num(c.rate_wobble)
    << ", \"frame_rate_wobble_period\": " << num(c.wobble_period) << ", \"first_frame\": " << num(c.first_frame)
    << ", \"imu_interval_jitter\": " << num(c.imu_jitter) << ", \"imu_interval_min\": " << num(st.imu_dt_min)
    << ", \"imu_interval_max\": " << num(st.imu_dt_max) << ", \"frames_dropped\": " << st.frames_dropped
    << ", \"dropped_frames\": [" << dropped << "]},\n";
  const StatedImuNoise stated = statedImuNoise(imu, h.imu_statement);
  j << "    \"imu_noise_statement\": {\"factor\": " << num(h.imu_statement.factor)
    << ", \"convention\": " << quoted(toString(h.imu_statement.convention)) << ", \"written\": {\"acc_n\": "
    << num(stated.acc_n) << ", \"gyr_n\": " << num(stated.gyr_n) << ", \"acc_w\": " << num(stated.acc_w)
    << ", \"gyr_w\": " << num(stated.gyr_w) << "}, \"true_densities\": {\"acc_n\": " << num(imu.acc_n)
    << ", \"gyr_n\": " << num(imu.gyr_n) << ", \"acc_w\": " << num(imu.acc_w) << ", \"gyr_w\": "
    << num(imu.gyr_w) << "}, \"per_sample\": \"n * sqrt(2 * rate), w * sqrt(rate) at the nominal rate\"},\n";
  j << "    \"rolling_shutter\": {\"readout\": " << num(h.readout)
    << ", \"line_delay\": " << num(h.readout / g.layout().camera.height)
    << ", \"in_config\": " << (h.readout > 0.0 && h.rolling_shutter_known ? "true" : "false")
    << ", \"row_time\": \"t + (row - height / 2) * line_delay, t the frame's true time; events have none\"},\n"
    << "    \"exposure\": {\"time\": " << num(h.exposure.time) << ", \"blur_samples_max\": "
    << Exposure::kMaxBlurSamples << ", \"gain_steps\": [";
  for (size_t k = 0; k < h.exposure.steps.size(); ++k) {
    const GainStep& s = h.exposure.steps[k];
    j << (k ? ", " : "") << "{\"t\": " << num(s.t) << ", \"ramp\": " << num(s.ramp) << ", \"from\": " << num(s.from)
      << ", \"to\": " << num(s.to) << "}";
  }
  j << "], \"note\": \"frames only: each row averages renders spread over [t_row - time / 2, t_row + time / 2], "
       "one per 2 px of blur (or less) at the frame's motion (odd, up to blur_samples_max), times the gain at the "
       "frame's t (cosine ramps)\"},\n"
    << "    \"max_angular_rate\": " << num(st.max_angular_rate) << "\n  }";
  return j.str();
}

}  // namespace

void writeMetaJson(const std::string& out_dir, const SequenceGenerator& g, const SequenceStats& st) {
  const fs::path path = fs::path(out_dir) / "meta.json";
  const Layout& l = g.layout();
  const SimOptions& o = g.options();
  const Scene& sc = g.scene();
  const EventSynthesisConfig& e = o.events_config;
  const bool stereo = o.stereo;
  ImuSynthesizer imu0(o.imu, o.seed, o.imu_noise_free);  // same seed: the initial biases of the run
  // "standstill" keeps the first stop for one-stop readers; "standstills" lists them all.
  const std::vector<TimeWarp>& stops = g.trajectory().stops();
  std::string standstills;
  for (const TimeWarp& w : stops) standstills += (standstills.empty() ? "" : ", ") + standstillJson(w);
  std::ostringstream j;
  j << "{\n"
    << "  \"generator\": \"e2vins_sim\",\n"
    << "  \"layout\": " << quoted(toString(l.kind)) << ",\n"
    << "  \"level\": " << quoted(toString(o.level)) << ",\n"
    << "  \"seed\": " << o.seed << ",\n"
    << "  \"duration\": " << num(o.duration) << ",\n"
    << "  \"motion\": "
    << quoted(o.motion == MotionKind::kStreet ? "street" : o.motion == MotionKind::kRotation ? "rotation" : "handheld")
    << ",\n"
    << "  \"scenario\": " << quoted(toString(o.scenario)) << ",\n"
    << (g.handheld() ? "  \"profile\": \"handheld\",\n  \"handheld\": " + handheldJson(g, st) + ",\n" : "")
    << "  \"standstill\": " << (stops.empty() ? std::string("null") : standstillJson(stops.front())) << ",\n"
    << "  \"standstills\": [" << standstills << "],\n"
    << "  \"imu_noise_free\": " << (o.imu_noise_free ? "true" : "false") << ",\n"
    << "  \"events_enabled\": " << (o.events ? "true" : "false") << ",\n"
    << "  \"start_time\": " << o.start_time << ",\n"
    << "  \"clock\": "
    << (g.handheld() ? "\"bag time = start_time + sequence time; IMU and groundtruth.txt on the true (IMU) clock, "
                       "images, mask names (the image stamps) and events on the camera's (see handheld.clock)\""
                     : "\"bag time = start_time + sequence time; groundtruth.txt and mask names use it\"")
    << ",\n"
    << "  \"frame_rate\": " << num(l.frame_rate) << ",\n"
    << "  \"imu_rate\": " << num(o.imu.rate) << ",\n"
    << "  \"event_sample_rate\": " << num(l.frame_rate * g.substeps()) << ",\n"
    << "  \"event_packet_length\": " << num(SequenceGenerator::kPacketLength) << ",\n"
    << "  \"image_noise_sigma\": " << num(SequenceGenerator::kImageNoise) << ",\n"
    << "  \"image_encoding\": \"bgr8\",\n"
    << "  \"topics\": {\"image\": " << quoted(l.image_topic) << ", \"imu\": " << quoted(l.imu_topic)
    << (stereo ? ", \"image1\": " + quoted(l.right_image_topic) : "")
    << ", \"events\": " << quoted(o.events ? l.event_topic : "") << ", \"odometry\": " << quoted(l.odometry_topic)
    << "},\n"
    << "  \"event_message_type\": " << quoted(eventArrayDataType(l.event_kind)) << ",\n"
    << "  \"frame_id\": " << quoted(l.frame_id) << ",\n"
    << "  \"camera\": {\"model\": \"PINHOLE\", \"width\": " << l.camera.width << ", \"height\": " << l.camera.height
    << ", \"fx\": " << num(l.camera.fx) << ", \"fy\": " << num(l.camera.fy) << ", \"cx\": " << num(l.camera.cx)
    << ", \"cy\": " << num(l.camera.cy) << ", \"k1\": " << num(l.camera.k1) << ", \"k2\": " << num(l.camera.k2)
    << ", \"p1\": " << num(l.camera.p1) << ", \"p2\": " << num(l.camera.p2) << "},\n"
    << "  \"body_T_cam0\": [" << matrixRows(l.body_T_cam.matrix()) << "],\n"
    << (stereo ? "  \"stereo\": {\"baseline\": " + num(l.stereo_baseline) + ", \"frame_id1\": " +
                     quoted(l.right_frame_id) + ", \"note\": \"cam1 = cam0's intrinsics, cam0 shifted along "
                     "its +x by the baseline; events and masks are cam0's\"},\n  \"body_T_cam1\": [" +
                     matrixRows(l.body_T_cam1.matrix()) + "],\n"
               : "")
    << "  \"gravity\": [0, 0, " << num(-o.imu.g_norm) << "],\n"
    << "  \"imu_noise\": {\"acc_n\": " << num(o.imu.acc_n) << ", \"gyr_n\": " << num(o.imu.gyr_n)
    << ", \"acc_w\": " << num(o.imu.acc_w) << ", \"gyr_w\": " << num(o.imu.gyr_w)
    << ", \"acc_bias0_sigma\": " << num(o.imu.acc_bias0_sigma) << ", \"gyr_bias0_sigma\": "
    << num(o.imu.gyr_bias0_sigma)
    << ", \"discrete\": \"white noise sigma = n / sqrt(dt), bias step sigma = w * sqrt(dt)\"},\n"
    << "  \"imu_initial_bias\": {\"acc\": " << array(imu0.accBias()) << ", \"gyr\": " << array(imu0.gyrBias())
    << "},\n"
    << "  \"event_synthesis\": {\"threshold_pos\": " << num(e.threshold_pos) << ", \"threshold_neg\": "
    << num(e.threshold_neg) << ", \"threshold_sigma\": " << num(e.threshold_sigma)
    << ", \"refractory_period\": " << num(e.refractory_period) << ", \"shot_noise_rate\": "
    << num(e.shot_noise_rate) << ", \"leak_rate\": " << num(e.leak_rate) << ", \"log_eps\": " << num(e.log_eps)
    << ", \"seed\": " << e.seed << "},\n"
    << "  \"mask_definition\": \"255 where the first surface hit by the pixel's ray is a dynamic object "
       "moving faster than "
    << num(kMovingSpeed) << " m/s at the frame time, 0 elsewhere\",\n"
    << "  \"scene\": {\"facade_y\": [" << num(sc.facade_y[0]) << ", " << num(sc.facade_y[1])
    << "], \"road_half_width\": " << num(sc.road_half_width) << ", \"sky\": " << num(sc.sky)
    << ", \"buildings\": " << sc.buildings[0].size() + sc.buildings[1].size()
    << ", \"static_boxes\": " << sc.boxes.size() << ",\n    \"agents\": [";
  for (size_t k = 0; k < sc.agents.size(); ++k) {
    const Agent& a = sc.agents[k];
    j << (k ? "," : "") << "\n      {\"kind\": " << quoted(a.kind) << ", \"half_size\": " << array(a.half_size)
      << ", \"start\": " << array(a.start) << ", \"direction\": " << array(a.direction) << ", \"speed_knots\": [";
    for (size_t i = 0; i < a.profile.knots().size(); ++i) {
      j << (i ? ", " : "") << "[" << num(a.profile.knots()[i].t) << ", " << num(a.profile.knots()[i].v) << "]";
    }
    j << "]" << cameraClockJson(a) << "}";
  }
  j << "]},\n"
    << "  \"stats\": {\"frames\": " << st.frames << ", \"imu_samples\": " << st.imu_samples
    << ", \"event_samples\": " << st.event_samples << ", \"event_packets\": " << st.packets
    << ", \"events\": " << st.events << ", \"on_fraction\": "
    << num(st.events ? static_cast<double>(st.on_events) / st.events : 0.0)
    << ", \"events_per_second\": " << num(st.events / o.duration)
    << ", \"mean_mask_fraction\": " << num(st.mean_mask_fraction)
    << ", \"max_mask_fraction\": " << num(st.max_mask_fraction) << ", \"path_length\": " << num(st.path_length)
    << "},\n"
    << "  \"files\": {\"bag\": \"sequence.bag\", \"groundtruth\": \"groundtruth.txt\", \"imu_biases\": "
       "\"imu_biases.txt\", \"masks\": \"masks/<t in ns>.png\", \"config\": \"config/e2vins.yaml\", "
       "\"calibration\": \"config/cam0.yaml\""
    << (stereo ? ", \"calibration1\": \"config/cam1.yaml\"" : "") << "}\n"
    << "}\n";
  std::ofstream f(path);
  f << j.str();
  if (!f) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace sim
}  // namespace e2vins
