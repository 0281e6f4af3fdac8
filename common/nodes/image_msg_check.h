// Sanity check of a sensor_msgs/Image before cv_bridge wraps its buffer:
// cv_bridge trusts width, height and step, so a short or inconsistent
// message would be read out of bounds. Header-only, shared by the nodes.
#pragma once

#include <cstddef>
#include <exception>
#include <string>

#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>

namespace e2vins {
namespace image_msg {

// True when the buffer holds height rows of step bytes, each at least
// width pixels wide; otherwise false and one line in `error`.
inline bool bufferIsConsistent(const sensor_msgs::Image& msg, std::string* error) {
  size_t bytes_per_pixel = 0;
  try {
    namespace enc = sensor_msgs::image_encodings;
    bytes_per_pixel = static_cast<size_t>(enc::numChannels(msg.encoding)) *
                      static_cast<size_t>(enc::bitDepth(msg.encoding)) / 8;
  } catch (const std::exception&) {
    *error = "image encoding '" + msg.encoding + "' is unknown";
    return false;
  }
  if (msg.width == 0 || msg.height == 0) {
    *error = "image is empty (" + std::to_string(msg.width) + "x" + std::to_string(msg.height) + ")";
    return false;
  }
  const size_t row = static_cast<size_t>(msg.width) * bytes_per_pixel;
  if (msg.step < row) {
    *error = "image step " + std::to_string(msg.step) + " is shorter than a row of " +
             std::to_string(row) + " bytes";
    return false;
  }
  const size_t needed = static_cast<size_t>(msg.step) * msg.height;
  if (msg.data.size() < needed) {
    *error = "image data has " + std::to_string(msg.data.size()) + " bytes, " + std::to_string(needed) +
             " expected";
    return false;
  }
  return true;
}

}  // namespace image_msg
}  // namespace e2vins
