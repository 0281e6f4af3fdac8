// The one reader of TUM trajectory files (`t tx ty tz qx qy qz qw`, one pose
// a line): ground truth and the runs' trajectory_tum.txt alike.
#pragma once

#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

#include "e2vins/common/types.h"

namespace e2vins {

// what() is "<source>:<line>: <problem>" (or "<source>: <problem>").
class TumFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Blank lines and lines whose first non-blank character is '#' are skipped;
// fields are separated by blanks or commas. Every other line must hold
// exactly 8 finite numbers with a non-zero quaternion, and stamps must
// increase strictly. Quaternions come back normalised. source names the
// input in the messages.
std::vector<TimedPose> parseTumTrajectory(std::istream& in, const std::string& source);

// The file at path; TumFormatError also when it cannot be opened.
std::vector<TimedPose> readTumTrajectory(const std::string& path);

}  // namespace e2vins
