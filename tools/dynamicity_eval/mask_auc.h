// ROC AUC of a dynamicity map against boolean motion masks, pooled over
// frames with a histogram of 65536 levels (the same quantization as the
// dumped PNGs, D * 65535), ties counting half: the figure tools/evaluate
// prints for the same maps.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace e2vins {

class MaskAuc {
 public:
  MaskAuc() : positive_(65536, 0), negative_(65536, 0) {}

  // dynamicity: CV_32F in [0, 1]; mask: CV_8U, > 127 = moving. Same size.
  void add(const cv::Mat& dynamicity, const cv::Mat& mask);
  double auc() const;  // NaN when a class is empty
  uint64_t positives() const;
  uint64_t negatives() const;
  // Share of the moving (or static) pixels whose D exceeds `level` (NaN when
  // that class is empty): the calibration, which the AUC does not see.
  double fractionAbove(double level, bool moving) const;

 private:
  std::vector<uint64_t> positive_, negative_;
};

}  // namespace e2vins
