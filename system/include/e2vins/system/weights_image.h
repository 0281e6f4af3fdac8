// The feature-weights picture for rviz: each feature a dot on the frame,
// coloured from red (w = 0) through yellow to green (w = 1).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "e2vins/system/pipeline_outputs.h"

namespace e2vins {

// BGR colour of a weight in [0, 1] (clamped).
cv::Scalar weightColour(double weight);

// gray: CV_8UC1 backdrop; returns a CV_8UC3 image.
cv::Mat drawFeatureWeights(const cv::Mat& gray, const std::vector<FeatureWeightRecord>& weights);

}  // namespace e2vins
