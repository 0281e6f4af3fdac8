// Typed, validated access to a %YAML:1.0 file through cv::FileStorage.
// Every failure throws ConfigError naming the file and the key.
#pragma once

#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/persistence.hpp>

#include "e2vins/common/config_error.h"

namespace e2vins {

class YamlReader {
 public:
  explicit YamlReader(const std::string& path);

  const std::string& path() const { return path_; }
  // Keys may be dotted ("projection_parameters.fx") to reach into maps.
  bool has(const std::string& key) const;

  std::string requireString(const std::string& key);
  int requireInt(const std::string& key, int min_value = -2147483647, int max_value = 2147483647);
  double requireDouble(const std::string& key, double min_value = -1e300, double max_value = 1e300);
  Eigen::MatrixXd requireMatrix(const std::string& key, int rows, int cols);

  std::string optionalString(const std::string& key, const std::string& fallback);
  int optionalInt(const std::string& key, int fallback, int min_value = -2147483647,
                  int max_value = 2147483647);
  double optionalDouble(const std::string& key, double fallback, double min_value = -1e300,
                        double max_value = 1e300);
  // Booleans: 0/1 as VINS-Fusion writes them, or true/false, also with a
  // trailing "# comment" (cv::FileStorage keeps it in the scalar, as DynaVINS
  // configs write `dyna_on: true # ...`). A fractional number is rounded to
  // the nearest integer, as VINS-Fusion's integer read does, with a warning.
  bool optionalBool(const std::string& key, bool fallback);
  // Warnings collected while reading (one line each), then cleared.
  std::vector<std::string> takeWarnings();

  // Marks a key as known without reading it (keys of VINS-Fusion features we ignore).
  void markKnown(const std::string& key);
  // Top-level keys present in the file that no call above touched.
  std::vector<std::string> unreadKeys() const;

  [[noreturn]] void fail(const std::string& key, const std::string& reason) const;

 private:
  std::vector<std::string> warnings_;
  cv::FileNode node(const std::string& key) const;
  void markRead(const std::string& key);

  std::string path_;
  cv::FileStorage storage_;
  std::set<std::string> read_keys_;
};

}  // namespace e2vins
