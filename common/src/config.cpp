#include "e2vins/common/config.h"

#include <cstdlib>
#include <fstream>
#include <set>

#include "e2vins/common/yaml_reader.h"

namespace e2vins {
namespace {

// VINS-Fusion / DynaVINS keys of features we do not implement (loop closure,
// GPU; multiple_thread: the front ends and the estimator are separate nodes,
// and the offline runner overlaps them unless --sequential): known, so not warned about as typos.
const char* const kIgnoredKeys[] = {
    "load_previous_pose_graph", "pose_graph_save_path", "save_image", "use_gpu", "use_gpu_acc_flow",
    "use_gpu_ceres", "pose_graph_result_path", "skip_cnt", "skip_dis", "loop_closure", "pattern_file",
    "brief_pattern_file", "fast_relocalization", "min_loop_num", "nonlinear_opt",
    "visualize_imu_forward", "visualize_camera_size", "model_type", "camera_name",
    "use_ransac", "use_dyna_init", "dyna_init_thresh", "dynamic_thresh", "extrinsicRotation",
    "extrinsicTranslation", "ex_calib_result_path", "vins_res_path", "support_path", "multiple_thread"};

std::string directoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::string absolutePath(const std::string& path) {
  if (!path.empty() && path[0] == '/') return path;
  const char* pwd = std::getenv("PWD");
  return (pwd ? std::string(pwd) : std::string(".")) + "/" + path;
}

bool fileExists(const std::string& path) { return std::ifstream(path).good(); }

void requireInRange(const Config& c, const std::string& key, double value, double lo, double hi,
                    bool lo_open = false) {
  const bool below = lo_open ? value <= lo : value < lo;
  if (below || value > hi)
    throw ConfigError(c.source_file, key,
                      "value " + std::to_string(value) + " out of range " + (lo_open ? "(" : "[") +
                          std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

Eigen::Matrix4d readBodyTCam(YamlReader& yaml, const std::string& key) {
  const Eigen::Matrix4d T = yaml.requireMatrix(key, 4, 4);
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0)
    yaml.fail(key, "rotation part is not a proper rotation matrix");
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) yaml.fail(key, "last row must be 0 0 0 1");
  return T;
}

CameraConfig readCamera(YamlReader& yaml, int index, bool use_imu, const std::string& config_dir) {
  const std::string calib_key = "cam" + std::to_string(index) + "_calib";
  CameraConfig camera;
  camera.calib_file = resolvePath(yaml.requireString(calib_key), config_dir);
  if (!fileExists(camera.calib_file))
    yaml.fail(calib_key, "calibration file not found: " + camera.calib_file);
  camera.model = loadCameraModel(camera.calib_file);
  const std::string extrinsic_key = "body_T_cam" + std::to_string(index);
  if (use_imu || yaml.has(extrinsic_key)) camera.body_T_cam = readBodyTCam(yaml, extrinsic_key);
  return camera;
}

// One line says how the noise values are read: a config written for VINS-Fusion
// and one with Kalibr densities differ by about 2/dt (400x at 200 Hz) in the
// information the IMU carries.
void readImuNoiseConvention(YamlReader& yaml, Config& c) {
  const std::string convention = yaml.optionalString("imu_noise_convention", "per_sample");
  if (convention == "per_sample") {
    c.imu_noise_convention = ImuNoiseConvention::kPerSample;
    c.warnings.push_back("IMU noise read as VINS-Fusion reads it: acc_n/gyr_n per sample, acc_w/gyr_w per sample "
                         "step (set imu_noise_convention: continuous for Kalibr densities); the estimator rescales "
                         "it from the data");
  } else if (convention == "continuous") {
    c.imu_noise_convention = ImuNoiseConvention::kContinuous;
  } else {
    yaml.fail("imu_noise_convention", "expected per_sample or continuous, got '" + convention + "'");
  }
}

// VINS-Fusion's camera model keeps the calibration file's image size
// whatever the config says (VINS-Fusion's KITTI raw and simulation configs
// disagree with their camera files); so do we, with a warning.
void takeImageSizeFromCalibration(Config& c) {
  if (c.cameras.empty() || !c.cameras[0].model) return;
  const CameraModel& model = *c.cameras[0].model;
  if (model.width() == c.image_width && model.height() == c.image_height) return;
  c.warnings.push_back("image size " + std::to_string(c.image_width) + "x" + std::to_string(c.image_height) +
                       " differs from calibration " + c.cameras[0].calib_file + " (" + std::to_string(model.width()) +
                       "x" + std::to_string(model.height()) + "): using the calibration's, as VINS-Fusion does");
  c.image_width = model.width();
  c.image_height = model.height();
}

void readDynamicityKeys(YamlReader& yaml, Config& c) {
  c.event_topic = yaml.optionalString("event_topic", "");
  c.event_window = yaml.optionalDouble("event_window", c.event_window);
  c.event_momentum = yaml.optionalDouble("event_momentum", c.event_momentum);
  c.dyn_mask_thresh = yaml.optionalDouble("dyn_mask_thresh", c.dyn_mask_thresh);

  // DynaVINS / EE-VINS spellings are aliases of ours; ours win when both exist.
  auto aliased = [&](const char* ours, const char* theirs, double fallback) {
    if (yaml.has(ours)) return yaml.requireDouble(ours);
    if (yaml.has(theirs)) {
      c.warnings.push_back(std::string("key '") + theirs + "' read as '" + ours + "'");
      return yaml.requireDouble(theirs);
    }
    yaml.markKnown(ours);
    return fallback;
  };
  c.lambda_static = aliased("lambda_static", "regularization_lambda", c.lambda_static);
  c.lambda_momentum = aliased("lambda_momentum", "momentum_lambda", c.lambda_momentum);
  c.margin_weight_thresh = aliased("margin_weight_thresh", "margin_feature_thresh", c.margin_weight_thresh);
  c.lambda_event = yaml.optionalDouble("lambda_event", c.lambda_event);
  c.alternating_max_iter = yaml.optionalInt("alternating_max_iter", c.alternating_max_iter);
  c.alternating_converge = yaml.optionalDouble("alternating_converge", c.alternating_converge);
  c.min_effective_features = yaml.optionalInt("min_effective_features", c.min_effective_features);

  if (yaml.has("dynamicity_mode")) {
    const std::string mode = yaml.requireString("dynamicity_mode");
    if (!parseDynamicityMode(mode, &c.dynamicity_mode))
      yaml.fail("dynamicity_mode", "expected off, residual or events, got '" + mode + "'");
  } else if (yaml.has("dyna_on")) {
    const bool on = yaml.optionalBool("dyna_on", false);
    c.dynamicity_mode = !on ? DynamicityMode::kOff
                            : (c.event_topic.empty() ? DynamicityMode::kResidual : DynamicityMode::kEvents);
    c.warnings.push_back(std::string("key 'dyna_on' read as dynamicity_mode: ") + toString(c.dynamicity_mode));
  } else {
    yaml.markKnown("dynamicity_mode");
    // Without an event source the full method has nothing to read.
    c.dynamicity_mode = c.event_topic.empty() ? DynamicityMode::kResidual : DynamicityMode::kEvents;
  }

  EventSynthesisConfig& s = c.event_synthesis;
  s.threshold_pos = yaml.optionalDouble("synth_threshold_pos", s.threshold_pos);
  s.threshold_neg = yaml.optionalDouble("synth_threshold_neg", s.threshold_neg);
  s.threshold_sigma = yaml.optionalDouble("synth_threshold_sigma", s.threshold_sigma);
  s.refractory_period = yaml.optionalDouble("synth_refractory_period", s.refractory_period);
  s.shot_noise_rate = yaml.optionalDouble("synth_shot_noise_rate", s.shot_noise_rate);
  s.leak_rate = yaml.optionalDouble("synth_leak_rate", s.leak_rate);
  s.seed = static_cast<unsigned>(yaml.optionalInt("synth_seed", static_cast<int>(s.seed), 0));
}

}  // namespace

const char* toString(DynamicityMode mode) {
  switch (mode) {
    case DynamicityMode::kOff: return "off";
    case DynamicityMode::kResidual: return "residual";
    case DynamicityMode::kEvents: return "events";
  }
  return "?";
}

bool parseDynamicityMode(const std::string& text, DynamicityMode* mode) {
  if (text == "off") *mode = DynamicityMode::kOff;
  else if (text == "residual") *mode = DynamicityMode::kResidual;
  else if (text == "events") *mode = DynamicityMode::kEvents;
  else return false;
  return true;
}

std::string resolvePath(const std::string& path, const std::string& base_dir) {
  std::string expanded = path;
  if (!expanded.empty() && expanded[0] == '~') {
    const char* home = std::getenv("HOME");
    expanded = std::string(home ? home : "") + expanded.substr(1);
  }
  if (expanded.empty() || expanded[0] == '/' || base_dir.empty()) return expanded;
  return base_dir + "/" + expanded;
}

Config loadConfig(const std::string& yaml_path) {
  Config c;
  c.source_file = absolutePath(yaml_path);
  YamlReader yaml(c.source_file);
  const std::string config_dir = directoryOf(c.source_file);

  c.use_imu = yaml.requireInt("imu", 0, 1) == 1;
  c.num_of_cam = yaml.requireInt("num_of_cam", 1, 2);
  c.imu_topic = c.use_imu ? yaml.requireString("imu_topic") : yaml.optionalString("imu_topic", "");
  c.image0_topic = yaml.requireString("image0_topic");
  c.image1_topic = c.stereo() ? yaml.requireString("image1_topic") : yaml.optionalString("image1_topic", "");
  c.output_path = resolvePath(yaml.optionalString("output_path", "~/e2vins_output"), "");
  c.image_width = yaml.requireInt("image_width", 1, 100000);
  c.image_height = yaml.requireInt("image_height", 1, 100000);
  for (int i = 0; i < c.num_of_cam; ++i) c.cameras.push_back(readCamera(yaml, i, c.use_imu, config_dir));
  c.estimate_extrinsic = yaml.optionalInt("estimate_extrinsic", 0, 0, 2);

  c.max_cnt = yaml.optionalInt("max_cnt", c.max_cnt, 1, 5000);
  c.min_dist = yaml.optionalInt("min_dist", c.min_dist, 1, 1000);
  c.freq = yaml.optionalDouble("freq", c.freq, 0, 1000);
  c.F_threshold = yaml.optionalDouble("F_threshold", c.F_threshold, 0, 100);
  c.show_track = yaml.optionalBool("show_track", c.show_track);
  c.flow_back = yaml.optionalBool("flow_back", c.flow_back);

  c.max_solver_time = yaml.optionalDouble("max_solver_time", c.max_solver_time);
  c.max_num_iterations = yaml.optionalInt("max_num_iterations", c.max_num_iterations, 1, 1000);
  c.keyframe_parallax = yaml.optionalDouble("keyframe_parallax", c.keyframe_parallax);
  c.window_size = yaml.optionalInt("window_size", c.window_size, 4, 50);
  c.stereo_min_disparity = yaml.optionalDouble("stereo_min_disparity", c.stereo_min_disparity, 0, 1000);
  c.init_motion_check = yaml.optionalInt("init_motion_check", c.init_motion_check, 0, 2);
  c.init_from_rest = yaml.optionalBool("init_from_rest", c.init_from_rest);

  if (c.use_imu) {
    c.acc_n = yaml.requireDouble("acc_n");
    c.gyr_n = yaml.requireDouble("gyr_n");
    c.acc_w = yaml.requireDouble("acc_w");
    c.gyr_w = yaml.requireDouble("gyr_w");
    c.g_norm = yaml.requireDouble("g_norm");
    readImuNoiseConvention(yaml, c);
  } else {
    for (const char* key : {"acc_n", "gyr_n", "acc_w", "gyr_w", "g_norm", "imu_noise_convention"})
      yaml.markKnown(key);
  }
  c.estimate_td = yaml.optionalBool("estimate_td", false);
  c.td = yaml.optionalDouble("td", 0.0, -1.0, 1.0);
  if (yaml.optionalBool("rolling_shutter", false))
    c.rolling_shutter_readout = yaml.requireDouble("rolling_shutter_tr");
  else
    yaml.markKnown("rolling_shutter_tr");

  readDynamicityKeys(yaml, c);
  const std::string event_calib = yaml.optionalString("event_calib", "");
  if (event_calib.empty()) {
    c.event_calib_file = c.cameras[0].calib_file;
    c.event_camera = c.cameras[0].model;
  } else {
    c.event_calib_file = resolvePath(event_calib, config_dir);
    if (!fileExists(c.event_calib_file))
      yaml.fail("event_calib", "calibration file not found: " + c.event_calib_file);
    c.event_camera = loadCameraModel(c.event_calib_file);
  }

  for (std::string& warning : yaml.takeWarnings()) c.warnings.push_back(std::move(warning));
  for (const char* key : kIgnoredKeys) yaml.markKnown(key);
  for (const std::string& key : yaml.unreadKeys()) {
    c.unknown_keys.push_back(key);
    c.warnings.push_back("unknown key '" + key + "' ignored");
  }
  takeImageSizeFromCalibration(c);
  validateConfig(c);
  return c;
}

void validateConfig(const Config& c) {
  for (size_t i = 0; i < c.cameras.size(); ++i) {
    const auto& model = c.cameras[i].model;
    if (!model) throw ConfigError(c.source_file, "cam" + std::to_string(i) + "_calib", "camera model not loaded");
    if (model->width() != c.image_width || model->height() != c.image_height)
      throw ConfigError(c.source_file, "image_width",
                        "image size " + std::to_string(c.image_width) + "x" + std::to_string(c.image_height) +
                            " differs from calibration " + c.cameras[i].calib_file + " (" +
                            std::to_string(model->width()) + "x" + std::to_string(model->height()) + ")");
  }
  if (static_cast<int>(c.cameras.size()) != c.num_of_cam)
    throw ConfigError(c.source_file, "num_of_cam", "does not match the cameras configured");
  requireInRange(c, "max_solver_time", c.max_solver_time, 0, 10, true);
  requireInRange(c, "rolling_shutter_tr", c.rolling_shutter_readout, 0, 0.2);
  requireInRange(c, "keyframe_parallax", c.keyframe_parallax, 0, 1000, true);
  if (c.use_imu) {
    requireInRange(c, "acc_n", c.acc_n, 0, 100, true);
    requireInRange(c, "gyr_n", c.gyr_n, 0, 100, true);
    requireInRange(c, "acc_w", c.acc_w, 0, 100, true);
    requireInRange(c, "gyr_w", c.gyr_w, 0, 100, true);
    requireInRange(c, "g_norm", c.g_norm, 1, 20);
  }
  requireInRange(c, "event_window", c.event_window, 0, 1, true);
  requireInRange(c, "event_momentum", c.event_momentum, 0, 0.999999);
  requireInRange(c, "dyn_mask_thresh", c.dyn_mask_thresh, 0, 1);
  requireInRange(c, "lambda_static", c.lambda_static, 0, 1e6);
  requireInRange(c, "lambda_event", c.lambda_event, 0, 1e6);
  requireInRange(c, "lambda_momentum", c.lambda_momentum, 0, 1e6);
  requireInRange(c, "alternating_max_iter", c.alternating_max_iter, 1, 100);
  requireInRange(c, "alternating_converge", c.alternating_converge, 0, 1, true);
  requireInRange(c, "margin_weight_thresh", c.margin_weight_thresh, 0, 1);
  requireInRange(c, "min_effective_features", c.min_effective_features, 0, 10000);
  const EventSynthesisConfig& s = c.event_synthesis;
  requireInRange(c, "synth_threshold_pos", s.threshold_pos, 0, 10, true);
  requireInRange(c, "synth_threshold_neg", s.threshold_neg, 0, 10, true);
  requireInRange(c, "synth_threshold_sigma", s.threshold_sigma, 0, 10);
  requireInRange(c, "synth_refractory_period", s.refractory_period, 0, 1);
  requireInRange(c, "synth_shot_noise_rate", s.shot_noise_rate, 0, 1e4);
  requireInRange(c, "synth_leak_rate", s.leak_rate, 0, 1e4);
}

}  // namespace e2vins
