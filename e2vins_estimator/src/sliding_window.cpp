#include "e2vins/estimator/sliding_window.h"

namespace e2vins {

void SlidingWindow::clear() {
  for (Slot& s : slots_) s = Slot();
  newest_ = -1;
}

int SlidingWindow::append(double t) {
  const int k = newest_ + 1;
  slots_[k] = Slot();
  slots_[k].t = t;
  newest_ = k;
  return k;
}

void SlidingWindow::remove(int k) {
  for (int j = k; j < newest_; ++j) slots_[j] = slots_[j + 1];
  slots_[newest_] = Slot();
  --newest_;
}

void SlidingWindow::removeJoiningImu(int k) {
  const std::shared_ptr<ImuPreintegration>& removed = slots_[k].pre;
  const std::shared_ptr<ImuPreintegration>& next = slots_[k + 1].pre;
  if (removed && next) {
    // The first sample of the next interval is the last of the removed one.
    const auto& samples = next->samples();
    for (size_t j = 1; j < samples.size(); ++j) removed->push(samples[j]);
  }
  std::shared_ptr<ImuPreintegration> joined = removed ? removed : next;
  remove(k);
  slots_[k].pre = joined;
}

void SlidingWindow::setVelocity(int k, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) slots_[k].speedbias[i] = v[i];
}

void SlidingWindow::setBiases(int k, const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) {
  for (int i = 0; i < 3; ++i) {
    slots_[k].speedbias[3 + i] = ba[i];
    slots_[k].speedbias[6 + i] = bg[i];
  }
}

void SlidingWindow::transform(const Eigen::Matrix3d& R, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Quaterniond q(R);
  for (int k = 0; k <= newest_; ++k) {
    Slot& s = slots_[k];
    writePose(R * (posePosition(s.pose) - from) + to, q * poseRotation(s.pose), s.pose);
    Eigen::Map<Eigen::Vector3d> v(s.speedbias);
    v = R * v;
  }
}

}  // namespace e2vins
