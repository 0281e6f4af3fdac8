#include "e2vins/common/tum_trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace e2vins {
namespace {

constexpr int kTumFields = 8;

std::string excerpt(const std::string& line) { return line.size() > 60 ? line.substr(0, 60) + "..." : line; }

// The 8 numbers of one pose line; throws naming the line.
TimedPose parsePoseLine(std::string line, const std::string& where) {
  const std::string original = line;
  std::replace(line.begin(), line.end(), ',', ' ');
  std::istringstream fields(line);
  std::vector<std::string> tokens;
  for (std::string token; fields >> token;) tokens.push_back(token);
  if (static_cast<int>(tokens.size()) != kTumFields)
    throw TumFormatError(where + ": expected 8 fields 't tx ty tz qx qy qz qw', got " +
                         std::to_string(tokens.size()) + ": '" + excerpt(original) + "'");
  double values[kTumFields];
  for (int i = 0; i < kTumFields; ++i) {
    char* end = nullptr;
    values[i] = std::strtod(tokens[i].c_str(), &end);
    if (end == tokens[i].c_str() || *end != '\0')
      throw TumFormatError(where + ": not a number: '" + tokens[i] + "'");
    if (!std::isfinite(values[i])) throw TumFormatError(where + ": NaN or infinite value '" + tokens[i] + "'");
  }
  TimedPose pose;
  pose.t = values[0];
  pose.p = Eigen::Vector3d(values[1], values[2], values[3]);
  const Eigen::Quaterniond q(values[7], values[4], values[5], values[6]);  // w, x, y, z
  if (!(q.norm() > 1e-6)) throw TumFormatError(where + ": zero quaternion");
  pose.q = q.normalized();
  return pose;
}

}  // namespace

std::vector<TimedPose> parseTumTrajectory(std::istream& in, const std::string& source) {
  std::vector<TimedPose> poses;
  std::string line;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = source + ":" + std::to_string(line_number);
    TimedPose pose = parsePoseLine(line, where);
    if (!poses.empty() && !(pose.t > poses.back().t))
      throw TumFormatError(where + ": time not increasing");
    poses.push_back(pose);
  }
  if (in.bad()) throw TumFormatError(source + ": read error");
  return poses;
}

std::vector<TimedPose> readTumTrajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw TumFormatError(path + ": cannot open");
  return parseTumTrajectory(in, path);
}

}  // namespace e2vins
