#include "e2vins/common/yaml_reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <opencv2/core.hpp>

namespace e2vins {
namespace {

// OpenCV keeps a comment after an unquoted value ("dyna_on: true # note") in
// the string; YAML ends the value at a '#' that follows whitespace. (A quoted
// value with " #" inside is cut too: no key of ours needs one.)
std::string withoutTrailingComment(std::string value) {
  for (size_t i = 0; i < value.size(); ++i)
    if (value[i] == '#' && (i == 0 || value[i - 1] == ' ' || value[i - 1] == '\t')) {
      value.resize(i);
      break;
    }
  value.erase(value.find_last_not_of(" \t") + 1);
  value.erase(0, std::min(value.size(), value.find_first_not_of(" \t")));
  return value;
}

std::string firstLine(const std::string& text) {
  const auto end = text.find('\n');
  return end == std::string::npos ? text : text.substr(0, end);
}

std::string describe(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

ConfigError::ConfigError(const std::string& file, const std::string& key, const std::string& reason)
    : std::runtime_error(file + ": " + key + ": " + reason), file_(file), key_(key) {}

YamlReader::YamlReader(const std::string& path) : path_(path) {
  if (!std::ifstream(path).good()) throw ConfigError(path, "<file>", "cannot open file");
  try {
    storage_.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw ConfigError(path, "<yaml>", "not valid YAML: " + firstLine(e.err));
  }
  if (!storage_.isOpened()) throw ConfigError(path, "<yaml>", "not a readable %YAML:1.0 file");
}

cv::FileNode YamlReader::node(const std::string& key) const {
  cv::FileNode current = storage_.root();
  std::stringstream parts(key);
  std::string part;
  while (std::getline(parts, part, '.')) {
    if (!current.isMap()) return cv::FileNode();
    current = current[part];
    if (current.empty() || current.isNone()) return cv::FileNode();
  }
  return current;
}

void YamlReader::markRead(const std::string& key) { read_keys_.insert(key.substr(0, key.find('.'))); }
void YamlReader::markKnown(const std::string& key) { markRead(key); }

bool YamlReader::has(const std::string& key) const {
  const cv::FileNode n = node(key);
  return !n.empty() && !n.isNone();
}

void YamlReader::fail(const std::string& key, const std::string& reason) const {
  throw ConfigError(path_, key, reason);
}

std::string YamlReader::requireString(const std::string& key) {
  markRead(key);
  const cv::FileNode n = node(key);
  if (n.empty()) fail(key, "missing required key");
  if (!n.isString()) fail(key, "expected a string");
  return withoutTrailingComment(static_cast<std::string>(n));
}

int YamlReader::requireInt(const std::string& key, int min_value, int max_value) {
  markRead(key);
  const cv::FileNode n = node(key);
  if (n.empty()) fail(key, "missing required key");
  if (!n.isInt()) fail(key, "expected an integer");
  const int value = static_cast<int>(n);
  if (value < min_value || value > max_value)
    fail(key, "value " + std::to_string(value) + " out of range [" + std::to_string(min_value) + ", " +
                  std::to_string(max_value) + "]");
  return value;
}

double YamlReader::requireDouble(const std::string& key, double min_value, double max_value) {
  markRead(key);
  const cv::FileNode n = node(key);
  if (n.empty()) fail(key, "missing required key");
  if (!n.isInt() && !n.isReal()) fail(key, "expected a number");
  const double value = static_cast<double>(n);
  if (!std::isfinite(value)) fail(key, "value is not finite");
  if (value < min_value || value > max_value)
    fail(key, "value " + describe(value) + " out of range [" + describe(min_value) + ", " + describe(max_value) + "]");
  return value;
}

Eigen::MatrixXd YamlReader::requireMatrix(const std::string& key, int rows, int cols) {
  markRead(key);
  const cv::FileNode n = node(key);
  if (n.empty()) fail(key, "missing required key");
  // Check the declared size before OpenCV allocates it: a hostile "rows:
  // 1000000000" must be an error, not a huge allocation.
  if (n.isMap() && n["rows"].isInt() && n["cols"].isInt() &&
      (static_cast<int>(n["rows"]) != rows || static_cast<int>(n["cols"]) != cols))
    fail(key, "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix, got " +
                  std::to_string(static_cast<int>(n["rows"])) + "x" + std::to_string(static_cast<int>(n["cols"])));
  cv::Mat mat;
  try {
    n >> mat;
  } catch (const cv::Exception& e) {
    fail(key, "expected an !!opencv-matrix: " + firstLine(e.err));
  }
  if (mat.empty()) fail(key, "expected an !!opencv-matrix");
  if (mat.rows != rows || mat.cols != cols)
    fail(key, "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix, got " +
                  std::to_string(mat.rows) + "x" + std::to_string(mat.cols));
  mat.convertTo(mat, CV_64F);
  Eigen::MatrixXd result(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      result(r, c) = mat.at<double>(r, c);
      if (!std::isfinite(result(r, c))) fail(key, "matrix entry is not finite");
    }
  return result;
}

std::string YamlReader::optionalString(const std::string& key, const std::string& fallback) {
  return has(key) ? requireString(key) : (markRead(key), fallback);
}

int YamlReader::optionalInt(const std::string& key, int fallback, int min_value, int max_value) {
  return has(key) ? requireInt(key, min_value, max_value) : (markRead(key), fallback);
}

double YamlReader::optionalDouble(const std::string& key, double fallback, double min_value, double max_value) {
  return has(key) ? requireDouble(key, min_value, max_value) : (markRead(key), fallback);
}

bool YamlReader::optionalBool(const std::string& key, bool fallback) {
  markRead(key);
  const cv::FileNode n = node(key);
  if (n.empty()) return fallback;
  auto fromInt = [&](int value) {
    if (value != 0 && value != 1) fail(key, "expected 0 or 1, got " + std::to_string(value));
    return value == 1;
  };
  if (n.isInt()) return fromInt(static_cast<int>(n));
  if (n.isReal()) {
    const double value = static_cast<double>(n);
    if (!std::isfinite(value)) fail(key, "expected 0 or 1, got a non-finite number");
    const int rounded = static_cast<int>(std::lround(value));
    warnings_.push_back(path_ + ": " + key + ": " + std::to_string(value) + " read as the flag " +
                        std::to_string(rounded) + " (rounded, as VINS-Fusion reads an integer)");
    return fromInt(rounded);
  }
  if (n.isString()) {
    const std::string value = withoutTrailingComment(static_cast<std::string>(n));
    if (value == "true" || value == "True" || value == "1") return true;
    if (value == "false" || value == "False" || value == "0") return false;
  }
  fail(key, "expected a boolean (0/1 or true/false)");
}

std::vector<std::string> YamlReader::takeWarnings() {
  std::vector<std::string> out;
  out.swap(warnings_);
  return out;
}

std::vector<std::string> YamlReader::unreadKeys() const {
  std::vector<std::string> unread;
  const cv::FileNode root = storage_.root();
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string name = (*it).name();
    if (!read_keys_.count(name)) unread.push_back(name);
  }
  return unread;
}

}  // namespace e2vins
