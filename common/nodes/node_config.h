// Start-up of every E2-VINS node: read the private parameter ~config_file,
// load and validate the config, log its warnings. On any problem it prints one
// fatal line naming the file and the key, and the node exits before it
// subscribes to anything. Header-only ROS adapter (not part of the libraries).
#pragma once

#include <string>

#include <ros/ros.h>

#include "e2vins/common/config.h"

namespace e2vins {

inline bool loadNodeConfig(const ros::NodeHandle& private_nh, const char* node_name, Config* config) {
  std::string config_file;
  if (!private_nh.getParam("config_file", config_file) || config_file.empty()) {
    ROS_FATAL("%s: private parameter ~config_file is not set", node_name);
    return false;
  }
  try {
    *config = loadConfig(config_file);
  } catch (const ConfigError& e) {
    ROS_FATAL("%s", e.what());
    return false;
  } catch (const std::exception& e) {
    ROS_FATAL("%s: %s", config_file.c_str(), e.what());
    return false;
  }
  for (const std::string& warning : config->warnings)
    ROS_WARN("%s: %s: %s", node_name, config->source_file.c_str(), warning.c_str());
  return true;
}

}  // namespace e2vins
