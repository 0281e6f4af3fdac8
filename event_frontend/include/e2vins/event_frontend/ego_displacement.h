// How far the camera's own motion moves the static world in the image over
// one event window: per pixel, the distance (px) between where a static point
// seen at the window start appears then and at the frame time. Large where
// near structure passes by fast, small near the focus of expansion. The
// dynamicity map uses it to tell event evidence that the ego-motion explains
// (and whose compensation errors grow with it) from evidence it does not.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "e2vins/common/camera_model.h"
#include "e2vins/event_frontend/motion_compensation.h"

namespace e2vins {

// bins: the window's camera motions (oldest first; empty = no motion known,
// the result is then empty). inverse_depth: per-pixel CV_32F map or empty
// with constant_inverse_depth. Evaluated at the centres of cell x cell
// blocks and expanded to full size (CV_32F).
cv::Mat egoDisplacement(const CameraModel& camera, const std::vector<CameraMotionBin>& bins,
                        const cv::Mat& inverse_depth, float constant_inverse_depth, int cell = 8);

}  // namespace e2vins
