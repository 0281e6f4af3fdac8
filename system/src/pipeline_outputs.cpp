#include "e2vins/system/pipeline_outputs.h"

#include <sys/stat.h>

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "e2vins/estimator/initialization.h"

namespace e2vins {

bool makeDirectories(const std::string& path) {
  if (path.empty()) return false;
  std::string partial;
  std::stringstream parts(path);
  std::string part;
  if (path[0] == '/') partial = "/";
  while (std::getline(parts, part, '/')) {
    if (part.empty()) continue;
    partial += part + "/";
    if (mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) return false;
  }
  struct stat info;
  return stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode);
}

std::string jsonQuote(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof(buffer), "\\u%04x", c);
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

void JsonObject::set(const std::string& key, double value) {
  if (!std::isfinite(value)) {
    entries_.emplace_back(key, "null");
    return;
  }
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.10g", value);
  entries_.emplace_back(key, buffer);
}
void JsonObject::set(const std::string& key, int64_t value) { entries_.emplace_back(key, std::to_string(value)); }
void JsonObject::set(const std::string& key, const std::string& value) { entries_.emplace_back(key, jsonQuote(value)); }
void JsonObject::setBool(const std::string& key, bool value) { entries_.emplace_back(key, value ? "true" : "false"); }
void JsonObject::set(const std::string& key, const JsonObject& value) { entries_.emplace_back(key, value.dump(2)); }
void JsonObject::setStrings(const std::string& key, const std::vector<std::string>& values) {
  std::string encoded = "[";
  for (size_t i = 0; i < values.size(); ++i) encoded += (i ? ", " : "") + jsonQuote(values[i]);
  entries_.emplace_back(key, encoded + "]");
}

std::string JsonObject::dump(int indent) const {
  const std::string pad(indent + 2, ' ');
  std::string out = "{";
  for (size_t i = 0; i < entries_.size(); ++i) {
    std::string value = entries_[i].second;
    // Nested objects come indented for their own level; shift them to ours.
    for (size_t at = value.find('\n'); at != std::string::npos; at = value.find('\n', at + 1))
      value.insert(at + 1, std::string(indent, ' '));
    out += (i ? ",\n" : "\n") + pad + jsonQuote(entries_[i].first) + ": " + value;
  }
  return out + "\n" + std::string(indent, ' ') + "}";
}

namespace {
std::FILE* openOrThrow(const std::string& path, const char* header) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  if (header) std::fputs(header, f);
  return f;
}
}  // namespace

RunOutputs::RunOutputs(const std::string& out_dir, const std::string& dynamicity_dir)
    : dir_(out_dir), dynamicity_dir_(dynamicity_dir) {
  if (!makeDirectories(dir_)) throw std::runtime_error(dir_ + ": cannot create output directory");
  if (!dynamicity_dir_.empty() && !makeDirectories(dynamicity_dir_))
    throw std::runtime_error(dynamicity_dir_ + ": cannot create dynamicity directory");
  try {
    trajectory_ = openOrThrow(dir_ + "/trajectory_tum.txt", nullptr);
    timing_ = openOrThrow(dir_ + "/timing.csv", "t,tracker_ms,events_ms,solve_ms,total_ms\n");
    weights_ = openOrThrow(dir_ + "/weights.csv", "t,feature_id,u,v,dynamicity,weight\n");
    init_attempts_ = openOrThrow(dir_ + "/init_attempts.csv", (initAttemptCsvHeader() + "\n").c_str());
    vio_ = openOrThrow(dir_ + "/vio.csv", nullptr);
  } catch (...) {
    // No destructor runs for a constructor that throws (a caller may try another folder).
    for (std::FILE* f : {trajectory_, timing_, weights_, init_attempts_})
      if (f) std::fclose(f);
    throw;
  }
}

RunOutputs::~RunOutputs() {
  for (std::FILE* f : {trajectory_, timing_, weights_, init_attempts_, vio_})
    if (f) std::fclose(f);
}

void RunOutputs::writeInitAttempt(const std::string& csv_row) { std::fprintf(init_attempts_, "%s\n", csv_row.c_str()); }

void RunOutputs::writePose(const TimedPose& pose) {
  const Eigen::Quaterniond q = pose.q.normalized();
  std::fprintf(trajectory_, "%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", pose.t, pose.p.x(), pose.p.y(), pose.p.z(),
               q.x(), q.y(), q.z(), q.w());
  ++poses_;
}

void RunOutputs::writeVio(int64_t stamp_ns, const TimedPose& pose, const Eigen::Vector3d& velocity_world) {
  const Eigen::Quaterniond q = pose.q.normalized();
  std::fprintf(vio_, "%" PRId64 ",%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,\n", stamp_ns, pose.p.x(),
               pose.p.y(), pose.p.z(), q.w(), q.x(), q.y(), q.z(), velocity_world.x(), velocity_world.y(),
               velocity_world.z());
  ++vio_rows_;
}

void RunOutputs::writeTiming(const FrameTiming& timing) {
  std::fprintf(timing_, "%.9f,%.3f,%.3f,%.3f,%.3f\n", timing.t, timing.tracker_ms, timing.events_ms, timing.solve_ms,
               timing.total_ms);
}

void RunOutputs::writeWeights(double t, const std::vector<FeatureWeightRecord>& records) {
  for (const FeatureWeightRecord& r : records)
    std::fprintf(weights_, "%.9f,%" PRId64 ",%.2f,%.2f,%.4f,%.4f\n", t, r.feature_id, r.u, r.v, r.dynamicity, r.weight);
}

void RunOutputs::writeDynamicity(double t, const cv::Mat& dynamicity) {
  if (dynamicity_dir_.empty() || dynamicity.empty()) return;
  cv::Mat scaled;
  dynamicity.convertTo(scaled, CV_16U, 65535.0);
  const long long ns = std::llround(t * 1e9);
  const std::string path = dynamicity_dir_ + "/" + std::to_string(ns) + ".png";
  if (!cv::imwrite(path, scaled)) throw std::runtime_error(path + ": cannot write PNG");
}

void RunOutputs::writeSummary(const JsonObject& summary) {
  const std::string path = dir_ + "/summary.json";
  std::ofstream out(path);
  out << summary.dump() << "\n";
  if (!out) throw std::runtime_error(path + ": cannot write");
}

void RunOutputs::flush() {
  for (std::FILE* f : {trajectory_, timing_, weights_, init_attempts_, vio_}) std::fflush(f);
}

std::unique_ptr<RunOutputs> openRunOutputsWithFallback(const std::string& wanted,
                                                       const std::vector<std::string>& fallbacks,
                                                       std::string* fallback_note) {
  if (fallback_note) fallback_note->clear();
  std::string why_not;
  try {
    return std::make_unique<RunOutputs>(wanted);
  } catch (const std::runtime_error& e) {
    why_not = e.what();
  }
  std::string tried = wanted;
  for (const std::string& dir : fallbacks) {
    if (dir.empty() || dir == wanted) continue;
    try {
      auto outputs = std::make_unique<RunOutputs>(dir);
      if (fallback_note)
        *fallback_note = "output_path " + why_not + "; writing to " + dir + " instead";
      return outputs;
    } catch (const std::runtime_error&) {
      tried += ", " + dir;
    }
  }
  throw std::runtime_error("no writable output folder (tried " + tried + "): " + why_not);
}

std::vector<std::string> defaultOutputFallbacks() {
  std::vector<std::string> dirs;
  const char* ros_home = std::getenv("ROS_HOME");
  const char* home = std::getenv("HOME");
  if (ros_home && *ros_home)
    dirs.push_back(std::string(ros_home) + "/e2vins_output");
  else if (home && *home)
    dirs.push_back(std::string(home) + "/.ros/e2vins_output");
  dirs.push_back("/tmp/e2vins_output");
  return dirs;
}

}  // namespace e2vins
