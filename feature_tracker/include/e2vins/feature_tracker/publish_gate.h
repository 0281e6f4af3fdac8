// Decides which tracked frames are passed on, so that the estimator sees
// about `rate_hz` frames per second while the tracker still tracks them all.
#pragma once

namespace e2vins {

class PublishGate {
 public:
  // rate_hz <= 0: every frame passes.
  explicit PublishGate(double rate_hz) : rate_hz_(rate_hz) {}

  // Called once per tracked frame in time order; true if it is published.
  bool admit(double t);

  void reset() { started_ = false; }

 private:
  double rate_hz_;
  bool started_ = false;
  double anchor_t_ = 0.0;  // time of the first published frame of the run
  long published_ = 0;     // frames published since the anchor
};

}  // namespace e2vins
