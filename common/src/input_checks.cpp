#include "e2vins/common/input_checks.h"

#include <cmath>

namespace e2vins {

Admission ImuAdmission::check(const ImuSample& s, std::string* reason) {
  if (!std::isfinite(s.t) || !s.acc.allFinite() || !s.gyr.allFinite()) {
    *reason = "imu_not_finite";
    ++counters_[*reason];
    return Admission::kDrop;
  }
  if (has_last_ && s.t <= last_t_) {
    if (last_t_ - s.t > jump_back_) {
      *reason = "imu_time_jump_back";
      ++counters_[*reason];
      last_t_ = s.t;  // first sample of the restarted stream
      return Admission::kTimeJumpBack;
    }
    *reason = s.t == last_t_ ? "imu_duplicate_time" : "imu_backwards_time";
    ++counters_[*reason];
    return Admission::kDrop;
  }
  if (s.acc.cwiseAbs().maxCoeff() >= saturation_acc_ || s.gyr.cwiseAbs().maxCoeff() >= saturation_gyr_)
    ++counters_["imu_saturated_kept"];
  if (has_last_) longest_gap_ = std::max(longest_gap_, s.t - last_t_);
  has_last_ = true;
  last_t_ = s.t;
  return Admission::kAccept;
}

Admission FrameTimeAdmission::check(double t, std::string* reason) {
  if (!std::isfinite(t)) {
    *reason = kind_ + "_not_finite_time";
    ++counters_[*reason];
    return Admission::kDrop;
  }
  if (has_last_ && t <= last_t_) {
    if (last_t_ - t > jump_back_) {
      *reason = kind_ + "_time_jump_back";
      ++counters_[*reason];
      last_t_ = t;  // first frame of the restarted stream
      return Admission::kTimeJumpBack;
    }
    *reason = kind_ + (t == last_t_ ? "_duplicate_time" : "_out_of_order");
    ++counters_[*reason];
    return Admission::kDrop;
  }
  has_last_ = true;
  last_t_ = t;
  return Admission::kAccept;
}

}  // namespace e2vins
