// FeatureFrame <-> sensor_msgs/PointCloud, in the layout VINS front ends
// publish: points are the undistorted normalized (x, y, 1); channels, in
// order, id_of_point, u_of_point, v_of_point, velocity_x_of_point,
// velocity_y_of_point, then our camera_of_point and dynamicity_of_point.
// Header-only so the tracker node and the estimator node share it.
#pragma once

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include <ros/time.h>
#include <sensor_msgs/PointCloud.h>

#include "e2vins/common/types.h"

namespace e2vins {
namespace feature_msg {

constexpr const char* kId = "id_of_point";
constexpr const char* kU = "u_of_point";
constexpr const char* kV = "v_of_point";
constexpr const char* kVx = "velocity_x_of_point";
constexpr const char* kVy = "velocity_y_of_point";
constexpr const char* kCamera = "camera_of_point";
constexpr const char* kDynamicity = "dynamicity_of_point";

// Channel values are float32 on the wire: ids stay exact below 2^24.
constexpr double kMaxExactId = 16777216.0;

inline sensor_msgs::PointCloud toMsg(const FeatureFrame& frame,
                                     const std::string& frame_id = "world") {
  sensor_msgs::PointCloud msg;
  msg.header.stamp = ros::Time(frame.t);
  msg.header.frame_id = frame_id;
  const char* names[] = {kId, kU, kV, kVx, kVy, kCamera, kDynamicity};
  msg.channels.resize(7);
  for (size_t c = 0; c < msg.channels.size(); ++c) {
    msg.channels[c].name = names[c];
    msg.channels[c].values.reserve(frame.features.size());
  }
  msg.points.reserve(frame.features.size());
  for (const FeatureObservation& f : frame.features) {
    geometry_msgs::Point32 p;
    p.x = static_cast<float>(f.x);
    p.y = static_cast<float>(f.y);
    p.z = 1.0f;
    msg.points.push_back(p);
    const double values[] = {static_cast<double>(f.id), f.u, f.v, f.vx, f.vy,
                             static_cast<double>(f.camera), f.dynamicity};
    for (size_t c = 0; c < msg.channels.size(); ++c) {
      msg.channels[c].values.push_back(static_cast<float>(values[c]));
    }
  }
  return msg;
}

// The channel called `name`, or null. Channels are found by name so that a
// producer with a different order or extra channels still reads correctly.
inline const sensor_msgs::ChannelFloat32* findChannel(const sensor_msgs::PointCloud& msg,
                                                      const char* name) {
  for (const sensor_msgs::ChannelFloat32& ch : msg.channels) {
    if (ch.name == name) return &ch;
  }
  return nullptr;
}

// Fills `frame`; on a malformed message returns false, leaves `frame`
// untouched and puts one line into `error`. The five VINS channels are
// required; camera (default 0) and dynamicity (default 0) are optional.
inline bool fromMsg(const sensor_msgs::PointCloud& msg, FeatureFrame* frame, std::string* error) {
  auto fail = [error](const std::string& what) {
    if (error != nullptr) *error = "feature message: " + what;
    return false;
  };
  const size_t n = msg.points.size();
  const char* required[] = {kId, kU, kV, kVx, kVy};
  const sensor_msgs::ChannelFloat32* ch[5];
  for (int c = 0; c < 5; ++c) {
    ch[c] = findChannel(msg, required[c]);
    if (ch[c] == nullptr) return fail(std::string("missing channel '") + required[c] + "'");
  }
  const sensor_msgs::ChannelFloat32* camera = findChannel(msg, kCamera);
  const sensor_msgs::ChannelFloat32* dynamicity = findChannel(msg, kDynamicity);
  for (const sensor_msgs::ChannelFloat32* c : {ch[0], ch[1], ch[2], ch[3], ch[4], camera, dynamicity}) {
    if (c != nullptr && c->values.size() != n) {
      return fail("channel '" + c->name + "' has " + std::to_string(c->values.size()) +
                  " values for " + std::to_string(n) + " points");
    }
  }

  FeatureFrame out;
  out.t = msg.header.stamp.toSec();
  out.features.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const geometry_msgs::Point32& p = msg.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.z <= 0.0f) {
      return fail("point " + std::to_string(i) + " is not a finite point in front of the camera");
    }
    const double id = ch[0]->values[i];
    if (!std::isfinite(id) || id < 0.0 || id >= kMaxExactId || id != std::floor(id)) {
      return fail("point " + std::to_string(i) + " has an invalid id " + std::to_string(id));
    }
    FeatureObservation f;
    f.id = static_cast<int64_t>(id);
    f.x = p.x / p.z;
    f.y = p.y / p.z;
    f.u = ch[1]->values[i];
    f.v = ch[2]->values[i];
    f.vx = ch[3]->values[i];
    f.vy = ch[4]->values[i];
    if (camera != nullptr) {
      const double cam = camera->values[i];
      if (!(cam == 0.0 || cam == 1.0)) {
        return fail("point " + std::to_string(i) + " has an invalid camera " + std::to_string(cam));
      }
      f.camera = static_cast<int>(cam);
    }
    if (dynamicity != nullptr) {
      const double d = dynamicity->values[i];
      f.dynamicity = std::isfinite(d) ? std::min(1.0, std::max(0.0, d)) : 0.0;
    }
    if (!std::isfinite(f.u) || !std::isfinite(f.v) || !std::isfinite(f.vx) || !std::isfinite(f.vy)) {
      return fail("point " + std::to_string(i) + " has a non-finite pixel or velocity");
    }
    out.features.push_back(f);
  }
  *frame = std::move(out);
  return true;
}

}  // namespace feature_msg
}  // namespace e2vins
