// Start-up of every E2-VINS node: find the config file (a plain command-line
// argument, as in VINS-Fusion's `rosrun vins vins_node config.yaml`, or the
// private parameter ~config_file), load and validate it, log its warnings. On
// any problem it prints one fatal line naming the file and the key, and the
// node exits before it subscribes to anything. Header-only ROS adapter (not
// part of the libraries).
#pragma once

#include <string>
#include <vector>

#include <ros/ros.h>

#include "e2vins/common/config.h"

namespace e2vins {

// Which config file a node reads, decided without ROS so that it can be tested.
struct ConfigFileChoice {
  std::string path;     // empty when error is set
  std::string error;    // one line: the node must not start
  std::string warning;  // one line: the node starts, but should say this
};

// argv: the command line as main() got it, before ros::init took the
// `name:=value` remappings out of it. param: ~config_file, null when unset.
//  - at most one plain argument (no ":="): the config file;
//  - it and `_config_file:=` on the same command line must agree;
//  - it wins over a ~config_file set elsewhere (a launch file, or left on the
//    parameter server by an earlier run: parameters outlive nodes), with a
//    warning naming both.
inline ConfigFileChoice chooseConfigFile(const std::vector<std::string>& argv, const std::string* param) {
  ConfigFileChoice choice;
  std::string program = argv.empty() ? "NODE" : argv[0];
  if (program.find('/') != std::string::npos) program = program.substr(program.find_last_of('/') + 1);
  const std::string usage = " (usage: rosrun e2vins " + program + " config.yaml, or _config_file:=config.yaml)";
  std::vector<std::string> plain;
  std::string command_line_param;
  for (size_t i = 1; i < argv.size(); ++i) {
    const std::string& arg = argv[i];
    const size_t assign = arg.find(":=");
    if (assign == std::string::npos) {
      if (!arg.empty()) plain.push_back(arg);
    } else if (arg.compare(0, assign, "_config_file") == 0 || arg.compare(0, assign, "~config_file") == 0) {
      command_line_param = arg.substr(assign + 2);
    }
  }
  if (plain.size() > 1) {
    choice.error = "more than one config file argument:";
    for (const std::string& p : plain) choice.error += " '" + p + "'";
    choice.error += usage;
    return choice;
  }
  if (plain.empty()) {
    if (!param || param->empty()) {
      choice.error = "private parameter ~config_file is not set and no config file argument was given" + usage;
      return choice;
    }
    choice.path = *param;
    return choice;
  }
  choice.path = plain.front();
  if (!command_line_param.empty() && command_line_param != choice.path) {
    choice.error = "config file given twice: argument '" + choice.path + "' and _config_file:='" +
                   command_line_param + "'; give one";
    choice.path.clear();
    return choice;
  }
  if (param && !param->empty() && *param != choice.path)
    choice.warning = "reading the config file argument '" + choice.path + "', not ~config_file '" + *param +
                     "' (set by a launch file or left on the parameter server)";
  return choice;
}

// argv as for chooseConfigFile (empty: ~config_file only).
inline bool loadNodeConfig(const ros::NodeHandle& private_nh, const char* node_name,
                           const std::vector<std::string>& argv, Config* config) {
  std::string param;
  const bool param_set = private_nh.getParam("config_file", param);
  std::vector<std::string> args = argv;
  if (args.empty()) args.push_back(node_name);
  const ConfigFileChoice choice = chooseConfigFile(args, param_set ? &param : nullptr);
  if (!choice.error.empty()) {
    ROS_FATAL("%s: %s", node_name, choice.error.c_str());
    return false;
  }
  if (!choice.warning.empty()) ROS_WARN("%s: %s", node_name, choice.warning.c_str());
  const std::string& config_file = choice.path;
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

inline bool loadNodeConfig(const ros::NodeHandle& private_nh, const char* node_name, Config* config) {
  return loadNodeConfig(private_nh, node_name, {}, config);
}

}  // namespace e2vins
