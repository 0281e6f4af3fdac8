// How far a window of estimated body poses is from the simulator's truth.
#pragma once

#include <vector>

#include "e2vins/common/types.h"
#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace init_sim {

struct WindowScale {
  double scale = 0.0;  // estimated / true length: similarity alignment of the positions
  double span = 0.0;   // m, true distance between the first and last position
};

WindowScale windowScale(const std::vector<TimedPose>& window, const sim::Trajectory& truth);

// Angle between world up seen from the first pose's body, estimated and true.
double gravityErrorDeg(const std::vector<TimedPose>& window, const sim::Trajectory& truth);

}  // namespace init_sim
}  // namespace e2vins
