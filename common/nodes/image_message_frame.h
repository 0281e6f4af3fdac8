// sensor_msgs/Image -> cv::Mat in a format FramesToEvents reads, shared by
// frames_to_events_node and add_events_to_bag (both ROS; the library is not).
#pragma once

#include <string>

#include <cv_bridge/cv_bridge.h>
#include <opencv2/core.hpp>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>

namespace e2vins {

// mono8 -> CV_8UC1, mono16 -> CV_16UC1, bgr8 / rgb8 -> CV_8UC3 (BGR).
// Returns false with a one-line *error for any other encoding or bad data.
inline bool imageMessageToFrame(const sensor_msgs::ImageConstPtr& msg, cv::Mat* frame, std::string* error) {
  namespace enc = sensor_msgs::image_encodings;
  const std::string& encoding = msg->encoding;
  std::string target;
  size_t pixel_bytes = 1;
  if (encoding == enc::MONO8 || encoding == enc::MONO16 || encoding == enc::BGR8) {
    target = encoding;
    pixel_bytes = encoding == enc::MONO8 ? 1 : encoding == enc::MONO16 ? 2 : 3;
  } else if (encoding == enc::RGB8) {
    target = enc::BGR8;
    pixel_bytes = 3;
  } else {
    *error = "image encoding '" + encoding + "' is not supported (want mono8, mono16, bgr8 or rgb8)";
    return false;
  }
  // cv_bridge wraps the buffer as is: check it holds what the header claims.
  if (msg->width == 0 || msg->height == 0 || msg->step < msg->width * pixel_bytes ||
      msg->data.size() < static_cast<size_t>(msg->step) * msg->height) {
    *error = "bad image message: " + std::to_string(msg->width) + "x" + std::to_string(msg->height) + " " +
             encoding + " with step " + std::to_string(msg->step) + " and " + std::to_string(msg->data.size()) +
             " data bytes";
    return false;
  }
  try {
    *frame = cv_bridge::toCvShare(msg, target)->image;
  } catch (const std::exception& e) {  // cv_bridge::Exception and friends
    *error = std::string("bad image message: ") + e.what();
    return false;
  }
  return true;
}

}  // namespace e2vins
