// The files a run writes: trajectory_tum.txt, timing.csv,
// weights.csv, vio.csv (VINS-Fusion's layout), optional dynamicity PNGs, and
// summary.json at the end. Shared by the estimator node and the offline runner.
#pragma once

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "e2vins/common/types.h"

namespace e2vins {

struct FrameTiming {
  double t = 0.0;
  double tracker_ms = 0.0, events_ms = 0.0, solve_ms = 0.0, total_ms = 0.0;
};

struct FeatureWeightRecord {
  int64_t feature_id = 0;
  double u = 0.0, v = 0.0;
  double dynamicity = 0.0;
  double weight = 1.0;
};

// A flat JSON object of numbers, strings, booleans and nested objects, enough
// for summary.json without a JSON library.
class JsonObject {
 public:
  void set(const std::string& key, double value);
  void set(const std::string& key, int64_t value);
  void set(const std::string& key, const std::string& value);
  void set(const std::string& key, const char* value) { set(key, std::string(value)); }
  void setBool(const std::string& key, bool value);
  void set(const std::string& key, const JsonObject& value);
  void setStrings(const std::string& key, const std::vector<std::string>& values);
  std::string dump(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, std::string>> entries_;  // key -> encoded value, in order
};

std::string jsonQuote(const std::string& text);

class RunOutputs {
 public:
  // Creates out_dir (and dynamicity_dir when not empty). Throws
  // std::runtime_error naming the path when it cannot.
  RunOutputs(const std::string& out_dir, const std::string& dynamicity_dir = "");
  ~RunOutputs();
  RunOutputs(const RunOutputs&) = delete;
  RunOutputs& operator=(const RunOutputs&) = delete;

  void writePose(const TimedPose& pose);
  // One row of vio.csv, the layout VINS-Fusion writes for its users: stamp in
  // integer nanoseconds, position, quaternion w x y z, velocity in the world
  // frame, each followed by a comma (so a row ends in ","), no header line.
  void writeVio(int64_t stamp_ns, const TimedPose& pose, const Eigen::Vector3d& velocity_world);
  void writeTiming(const FrameTiming& timing);
  void writeWeights(double t, const std::vector<FeatureWeightRecord>& records);
  // One row of init_attempts.csv (see initAttemptCsvRow).
  void writeInitAttempt(const std::string& csv_row);
  // D in [0,1] (CV_32F) as a 16-bit PNG <t in ns>.png, value D * 65535.
  void writeDynamicity(double t, const cv::Mat& dynamicity);
  void writeSummary(const JsonObject& summary);
  // Flushes every open file (called per frame by long runs, so a kill loses little).
  void flush();

  const std::string& dir() const { return dir_; }
  size_t posesWritten() const { return poses_; }
  size_t vioRowsWritten() const { return vio_rows_; }

 private:
  std::string dir_, dynamicity_dir_;
  std::FILE* trajectory_ = nullptr;
  std::FILE* timing_ = nullptr;
  std::FILE* weights_ = nullptr;
  std::FILE* init_attempts_ = nullptr;
  std::FILE* vio_ = nullptr;
  size_t poses_ = 0, vio_rows_ = 0;
};

// RunOutputs in `wanted`, or, when that folder cannot be created or written
// (a config made on another machine: VINS-Fusion's say /home/<someone>/output/),
// in the first of `fallbacks` that works; then *fallback_note is one line
// naming both folders and why (empty when `wanted` worked). Throws
// std::runtime_error naming every folder tried when none works.
std::unique_ptr<RunOutputs> openRunOutputsWithFallback(const std::string& wanted,
                                                       const std::vector<std::string>& fallbacks,
                                                       std::string* fallback_note);
// $ROS_HOME/e2vins_output (ROS_HOME defaults to $HOME/.ros), then
// /tmp/e2vins_output.
std::vector<std::string> defaultOutputFallbacks();

// Creates a directory and its parents; false when it cannot.
bool makeDirectories(const std::string& path);

}  // namespace e2vins
