// The estimator's window slide: the oldest frame is marginalized into the
// prior, or the second newest is dropped (its IMU joins the newest
// interval); the prior's blocks follow the frames to their new slots.
#include <algorithm>
#include <memory>
#include <string>

#include "e2vins/estimator/estimator.h"
#include "e2vins/estimator/window_residuals.h"

namespace e2vins {

WindowPoses Estimator::windowPosesForFeatures() const {
  WindowPoses w;
  for (int k = 0; k <= std::max(window_.newest(), 0); ++k) {
    w.p.push_back(window_.position(k));
    w.q.push_back(window_.rotation(k));
  }
  w.R_bc = poseRotation(extrinsic_).toRotationMatrix();
  w.t_bc = posePosition(extrinsic_);
  w.has_cam1 = config_.stereo();
  w.R_bc1 = poseRotation(extrinsic1_).toRotationMatrix();
  w.t_bc1 = posePosition(extrinsic1_);
  return w;
}

void Estimator::slideWindow(bool marginalize_oldest) {
  if (window_.newest() < windowSize()) return;
  if (marginalize_oldest) {
    if (initialized_) {
      marginalizeOldest();
      features_.removeOldest(windowPosesForFeatures());
    } else {
      features_.removeOldestNoDepth();
    }
    window_.remove(0);
  } else {
    if (initialized_ && prior_) marginalizeSecondNewest();
    dropSecondNewest();
  }
  forgetWeightsOfLostFeatures();
}

// The prior becomes the linearization of everything the oldest frame's
// states and the depths anchored there took part in.
void Estimator::marginalizeOldest() {
  const int N = window_.newest();
  double* const pose0 = window_.poseBlock(0);
  double* const speedbias0 = window_.speedBiasBlock(0);
  Marginalizer marg;
  FactorStore store;
  for (const WindowResidual& w : windowResiduals(ResidualScope::kOldestFrame, &store).residuals) {
    MarginalizationResidual r;
    r.cost = w.cost;
    r.loss = w.loss;
    r.blocks = w.blocks;
    for (size_t k = 0; k < r.blocks.size(); ++k)
      if (r.blocks[k] == pose0 || r.blocks[k] == speedbias0 || (w.inverse_depth && r.blocks[k] == w.inverse_depth))
        r.drop.push_back(static_cast<int>(k));
    marg.addResidual(r);
  }
  std::shared_ptr<MarginalizationPrior> prior;
  std::string error;
  if (marg.marginalize(&prior, &error)) {
    // Slot k's data is about to move to slot k-1.
    for (double*& b : prior->blocks) {
      for (int k = 1; k <= N; ++k) {
        if (b == window_.poseBlock(k)) { b = window_.poseBlock(k - 1); break; }
        if (b == window_.speedBiasBlock(k)) { b = window_.speedBiasBlock(k - 1); break; }
      }
    }
    prior_ = prior;
  } else {
    prior_.reset();
  }
}

// Only the prior can refer to the second newest frame's states (its
// reprojections and IMU terms are dropped with it).
void Estimator::marginalizeSecondNewest() {
  const int N = window_.newest();
  double* const pose = window_.poseBlock(N - 1);
  double* const speedbias = window_.speedBiasBlock(N - 1);
  bool touches = false;
  for (double* b : prior_->blocks) touches |= (b == pose || b == speedbias);
  if (!touches) return;
  Marginalizer marg;
  FactorStore store;
  MarginalizationResidual r;
  r.cost = store.keep(new MarginalizationFactor(prior_));
  r.blocks = prior_->blocks;
  for (size_t k = 0; k < r.blocks.size(); ++k)
    if (r.blocks[k] == pose || r.blocks[k] == speedbias) r.drop.push_back(static_cast<int>(k));
  marg.addResidual(r);
  std::shared_ptr<MarginalizationPrior> prior;
  std::string error;
  if (marg.marginalize(&prior, &error)) {
    // The newest frame's data is about to move to slot N-1.
    for (double*& b : prior->blocks) {
      if (b == window_.poseBlock(N)) b = window_.poseBlock(N - 1);
      if (b == window_.speedBiasBlock(N)) b = window_.speedBiasBlock(N - 1);
    }
    prior_ = prior;
  } else {
    prior_.reset();
  }
}

// Removes slot N-1 = newest-1; its IMU data joins the newest interval.
void Estimator::dropSecondNewest() {
  const int N = window_.newest();
  features_.removeSecondNewest(N);
  window_.removeJoiningImu(N - 1);
}

void Estimator::forgetWeightsOfLostFeatures() {
  for (auto it = weights_.begin(); it != weights_.end();)
    it = features_.tracks().count(it->first) ? std::next(it) : weights_.erase(it);
}

}  // namespace e2vins
