// The one validated configuration of E2-VINS, read from a VINS-Fusion style
// YAML file (%YAML:1.0, cv::FileStorage) plus the e2vins keys.
// Built once at start-up and passed down explicitly; never a global.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "e2vins/common/camera_model.h"
#include "e2vins/common/config_error.h"

namespace e2vins {

enum class DynamicityMode { kOff, kResidual, kEvents };
// How acc_n, gyr_n, acc_w, gyr_w are meant. A VINS-format
// config means VINS-Fusion's per-sample values unless it says otherwise.
enum class ImuNoiseConvention { kPerSample, kContinuous };
const char* toString(DynamicityMode mode);
// Parses "off" | "residual" | "events"; returns false for anything else.
bool parseDynamicityMode(const std::string& text, DynamicityMode* mode);

// Frames-to-events converter parameters (V2E-like), with sensible defaults.
struct EventSynthesisConfig {
  // Log-intensity contrast thresholds (v2e-like; a simulator sequence's
  // config carries its own sensor's values).
  double threshold_pos = 0.22;     // ON
  double threshold_neg = 0.22;     // OFF
  double threshold_sigma = 0.03;   // per-pixel spread of the thresholds
  double refractory_period = 5e-4; // s
  double shot_noise_rate = 0.1;    // Hz per pixel
  double leak_rate = 0.05;         // Hz per pixel
  double log_eps = 1e-3;           // added to intensity in [0,1] before the log
  unsigned seed = 1;
};

struct CameraConfig {
  std::string calib_file;                   // resolved absolute path
  std::shared_ptr<const CameraModel> model; // loaded from calib_file
  Eigen::Matrix4d body_T_cam = Eigen::Matrix4d::Identity();
};

struct Config {
  std::string source_file;  // the YAML this was read from (absolute)

  // --- VINS-Fusion keys ---
  bool use_imu = true;           // imu
  int num_of_cam = 1;            // 1 = mono, 2 = stereo
  std::string imu_topic;
  std::string image0_topic;
  std::string image1_topic;
  std::string output_path;       // resolved, '~' expanded
  int image_width = 0;
  int image_height = 0;
  std::vector<CameraConfig> cameras;  // num_of_cam entries
  int estimate_extrinsic = 0;    // 0 fixed, 1 refine, 2 calibrate from scratch

  // feature tracker
  int max_cnt = 150;
  int min_dist = 30;
  double freq = 10.0;            // publish rate; 0 = every frame
  double F_threshold = 1.0;
  bool show_track = true;
  bool flow_back = true;
  // Before initialization, drop tracks that move against the camera's own
  // (gyro-rotation-known) motion and seed no corners near them (e2vins key
  // init_motion_check): 0 never, 1 in dynamicity modes residual and events
  // (mode off stays plain VINS for the ablation), 2 in every mode.
  int init_motion_check = 1;
  // Initialize from a standstill (gravity and gyroscope bias from the IMU at
  // rest, zero velocity; the scale comes when the camera moves) besides the
  // structure-from-motion initialization (e2vins key init_from_rest).
  bool init_from_rest = true;

  // optimization
  double max_solver_time = 0.04;   // s
  int max_num_iterations = 8;
  double keyframe_parallax = 10.0; // pixels
  int window_size = 10;
  // Stereo: cam1 matches with less disparity (pixels) are not used (e2vins
  // key): a matching bias of 0.02 px is already 0.5 % of depth at 4 px.
  double stereo_min_disparity = 4.0;

  // IMU noise, in the convention below (key imu_noise_convention:
  // per_sample as VINS-Fusion reads them, or continuous densities).
  double acc_n = 0.1, gyr_n = 0.01, acc_w = 0.001, gyr_w = 1e-4;
  ImuNoiseConvention imu_noise_convention = ImuNoiseConvention::kPerSample;
  double g_norm = 9.81;

  // time offset camera vs IMU
  bool estimate_td = false;
  double td = 0.0;
  // Rolling shutter (VINS-Mono's rolling_shutter / rolling_shutter_tr): the
  // readout time of one image (s), 0 for a global shutter.
  double rolling_shutter_readout = 0.0;

  // --- e2vins keys ---
  std::string event_topic;        // empty: no events
  std::string event_calib_file;   // resolved; defaults to cam0's
  std::shared_ptr<const CameraModel> event_camera;  // model of event_calib
  double event_window = 0.03;
  double event_momentum = 0.7;
  double dyn_mask_thresh = 0.9;  // only near-certain motion keeps new corners out
  DynamicityMode dynamicity_mode = DynamicityMode::kEvents;
  double lambda_static = 0.3;  // tuned on the simulator's ecmd/viode sequences at levels high and none
  double lambda_event = 4.0;
  double lambda_momentum = 0.1;
  int alternating_max_iter = 3;
  double alternating_converge = 0.9;
  double margin_weight_thresh = 0.1;
  int min_effective_features = 20;
  EventSynthesisConfig event_synthesis;

  // Keys seen in the file that nobody reads: warned about by the loader.
  std::vector<std::string> unknown_keys;
  // Other warnings worth one log line each (e.g. alias used).
  std::vector<std::string> warnings;

  bool hasEvents() const { return !event_topic.empty(); }
  bool stereo() const { return num_of_cam == 2; }
};

// Reads and validates a config. Throws ConfigError on any problem.
// Relative calibration paths resolve against the config's folder.
Config loadConfig(const std::string& yaml_path);

// Validates the value ranges of an already built config (loadConfig calls it;
// code that edits a config, e.g. a --mode override, calls it again).
void validateConfig(const Config& config);

// Expands a leading '~' and, when relative, resolves against base_dir.
std::string resolvePath(const std::string& path, const std::string& base_dir);

}  // namespace e2vins
