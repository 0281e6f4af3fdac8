// Admission checks for incoming IMU samples and frame times, shared by every
// node and the offline runner: bad data is counted by kind and dropped, never
// passed on, and a large jump back in time is reported so the caller resets.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "e2vins/common/types.h"

namespace e2vins {

// kTimeJumpBack: the sample is accepted as the first of a restarted stream;
// the caller resets everything downstream before using it.
enum class Admission { kAccept, kDrop, kTimeJumpBack };

// Counters by kind ("imu_nan", "imu_backwards", ...), for summary.json.
using DropCounters = std::map<std::string, uint64_t>;

class ImuAdmission {
 public:
  // A sample more than jump_back seconds older than the last one means the
  // stream restarted (bag looped); smaller steps back are dropped.
  explicit ImuAdmission(double jump_back = 1.0, double saturation_acc = 160.0, double saturation_gyr = 35.0)
      : jump_back_(jump_back), saturation_acc_(saturation_acc), saturation_gyr_(saturation_gyr) {}

  // On kDrop, *reason names the kind (also counted). Saturated samples are
  // accepted but counted: the sensor clipped, the value is still the best we have.
  Admission check(const ImuSample& sample, std::string* reason);
  void restart() { has_last_ = false; }

  const DropCounters& counters() const { return counters_; }
  double lastTime() const { return last_t_; }
  bool hasSamples() const { return has_last_; }
  // Longest gap between accepted samples so far, s.
  double longestGap() const { return longest_gap_; }

 private:
  double jump_back_, saturation_acc_, saturation_gyr_;
  bool has_last_ = false;
  double last_t_ = 0.0;
  double longest_gap_ = 0.0;
  DropCounters counters_;
};

// Frame stamps: strictly increasing, finite; a jump back resets like IMU.
class FrameTimeAdmission {
 public:
  explicit FrameTimeAdmission(const std::string& kind, double jump_back = 1.0)
      : kind_(kind), jump_back_(jump_back) {}
  Admission check(double t, std::string* reason);
  void restart() { has_last_ = false; }
  const DropCounters& counters() const { return counters_; }

 private:
  std::string kind_;
  double jump_back_;
  bool has_last_ = false;
  double last_t_ = 0.0;
  DropCounters counters_;
};

}  // namespace e2vins
