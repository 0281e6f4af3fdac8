// Files written next to the bag: ground truth (TUM), IMU biases, per-frame
// motion masks, the e2vins/VINS-Fusion config with its calibration, and
// meta.json with every parameter of the run.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "e2vins/sim/sequence.h"

namespace e2vins {
namespace sim {

// Clock of the written files and bag: start_time s + t, rounded to 1 ns.
int64_t stampNs(int64_t start_time, double t);
// "sssssssss.nnnnnnnnn" (exact, no floating point rounding).
std::string formatStamp(int64_t ns);

class OutputFiles {
 public:
  // Creates out_dir, out_dir/masks and out_dir/config. Throws
  // std::runtime_error (one line naming the path) when it cannot.
  OutputFiles(const std::string& out_dir, int64_t start_time);
  ~OutputFiles();
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;

  void writeImu(const BodyState& truth, const Eigen::Vector3d& acc_bias, const Eigen::Vector3d& gyr_bias);
  void writeMask(double t, const cv::Mat& mask);
  void close();

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  int64_t start_time_;
  std::FILE* groundtruth_ = nullptr;
  std::FILE* biases_ = nullptr;
};

// config/e2vins.yaml + config/cam0.yaml (+ config/cam1.yaml with --stereo) for this sequence.
void writeConfigFiles(const std::string& out_dir, const SequenceGenerator& generator);
// meta.json with every parameter and the run's statistics.
void writeMetaJson(const std::string& out_dir, const SequenceGenerator& generator, const SequenceStats& stats);

}  // namespace sim
}  // namespace e2vins
