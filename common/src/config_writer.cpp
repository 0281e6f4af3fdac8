#include "e2vins/common/config_writer.h"

#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace e2vins {
namespace {

// The shortest of 15-17 significant digits that reads back to the same double
// (0.04, not 0.040000000000000001).
std::string shortestExact(double value) {
  char text[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(text, sizeof(text), "%.*g", digits, value);
    if (std::strtod(text, nullptr) == value) break;
  }
  return text;
}

// Double-quoted, so that paths and topics with ':' or '#' stay one scalar.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

class YamlWriter {
 public:
  YamlWriter() {
    out_ << "%YAML:1.0\n";
  }
  void section(const char* title) { out_ << "\n# " << title << "\n"; }
  void key(const char* name, const std::string& value) { out_ << name << ": " << quoted(value) << "\n"; }
  void key(const char* name, const char* value) { key(name, std::string(value)); }
  void key(const char* name, double value) { out_ << name << ": " << shortestExact(value) << "\n"; }
  void key(const char* name, int value) { out_ << name << ": " << value << "\n"; }
  void key(const char* name, unsigned value) { out_ << name << ": " << value << "\n"; }
  // VINS-Fusion writes its flags as 0 / 1.
  void flag(const char* name, bool value) { out_ << name << ": " << (value ? 1 : 0) << "\n"; }
  void matrix(const std::string& name, const Eigen::Matrix4d& m) {
    out_ << name << ": !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n   data: [";
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) out_ << shortestExact(m(r, c)) << (r == 3 && c == 3 ? "]\n" : ", ");
  }
  std::string text() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

}  // namespace

std::string configToYaml(const Config& c) {
  YamlWriter w;
  w.section("sensors");
  w.key("imu", c.use_imu ? 1 : 0);
  w.key("num_of_cam", c.num_of_cam);
  w.key("imu_topic", c.imu_topic);
  w.key("image0_topic", c.image0_topic);
  w.key("image1_topic", c.image1_topic);
  w.key("output_path", c.output_path);
  w.key("image_width", c.image_width);
  w.key("image_height", c.image_height);
  for (size_t i = 0; i < c.cameras.size(); ++i) {
    const std::string index = std::to_string(i);
    w.key(("cam" + index + "_calib").c_str(), c.cameras[i].calib_file);
    w.matrix("body_T_cam" + index, c.cameras[i].body_T_cam);
  }
  w.key("estimate_extrinsic", c.estimate_extrinsic);

  w.section("feature tracker");
  w.key("max_cnt", c.max_cnt);
  w.key("min_dist", c.min_dist);
  w.key("freq", c.freq);
  w.key("F_threshold", c.F_threshold);
  w.flag("show_track", c.show_track);
  w.flag("flow_back", c.flow_back);
  w.key("init_motion_check", c.init_motion_check);
  w.flag("init_from_rest", c.init_from_rest);

  w.section("optimization");
  w.key("max_solver_time", c.max_solver_time);
  w.key("max_num_iterations", c.max_num_iterations);
  w.key("keyframe_parallax", c.keyframe_parallax);
  w.key("window_size", c.window_size);
  w.key("stereo_min_disparity", c.stereo_min_disparity);

  if (c.use_imu) {
    w.section("IMU noise");
    w.key("acc_n", c.acc_n);
    w.key("gyr_n", c.gyr_n);
    w.key("acc_w", c.acc_w);
    w.key("gyr_w", c.gyr_w);
    w.key("g_norm", c.g_norm);
    w.key("imu_noise_convention",
          c.imu_noise_convention == ImuNoiseConvention::kPerSample ? "per_sample" : "continuous");
  }

  w.section("time offset and shutter");
  w.flag("estimate_td", c.estimate_td);
  w.key("td", c.td);
  w.flag("rolling_shutter", c.rolling_shutter_readout > 0);
  w.key("rolling_shutter_tr", c.rolling_shutter_readout);

  w.section("events and dynamicity");
  w.key("event_topic", c.event_topic);
  w.key("event_calib", c.event_calib_file);
  w.key("event_window", c.event_window);
  w.key("event_momentum", c.event_momentum);
  w.key("dyn_mask_thresh", c.dyn_mask_thresh);
  w.key("dynamicity_mode", toString(c.dynamicity_mode));
  w.key("lambda_static", c.lambda_static);
  w.key("lambda_event", c.lambda_event);
  w.key("lambda_momentum", c.lambda_momentum);
  w.key("alternating_max_iter", c.alternating_max_iter);
  w.key("alternating_converge", c.alternating_converge);
  w.key("margin_weight_thresh", c.margin_weight_thresh);
  w.key("min_effective_features", c.min_effective_features);

  w.section("frames-to-events converter");
  const EventSynthesisConfig& s = c.event_synthesis;
  w.key("synth_threshold_pos", s.threshold_pos);
  w.key("synth_threshold_neg", s.threshold_neg);
  w.key("synth_threshold_sigma", s.threshold_sigma);
  w.key("synth_refractory_period", s.refractory_period);
  w.key("synth_shot_noise_rate", s.shot_noise_rate);
  w.key("synth_leak_rate", s.leak_rate);
  w.key("synth_seed", s.seed);
  return w.text();
}

}  // namespace e2vins
