// The exception the front-end classes throw on bad input (wrong image size
// or type, time going backwards). what() is one line; the caller decides to
// drop the frame (or, for the stereo matcher, only its stereo part).
#pragma once

#include <stdexcept>

namespace e2vins {

class TrackerInputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace e2vins
