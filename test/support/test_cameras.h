// Camera models for tests, built in one call (each test picks its own
// intrinsics: the values differ on purpose, the construction does not).
#pragma once

#include <memory>

#include "e2vins/common/camera_model.h"

namespace e2vins {
namespace test {

struct PinholeIntrinsics {
  int width = 346, height = 260;
  double fx = 250.0, fy = 250.0, cx = 173.0, cy = 130.0;
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;
};

inline std::shared_ptr<PinholeCamera> makePinhole(const PinholeIntrinsics& in) {
  PinholeCamera::Params p;
  p.width = in.width;
  p.height = in.height;
  p.fx = in.fx;
  p.fy = in.fy;
  p.cx = in.cx;
  p.cy = in.cy;
  p.k1 = in.k1;
  p.k2 = in.k2;
  p.p1 = in.p1;
  p.p2 = in.p2;
  return std::make_shared<PinholeCamera>(p);
}

struct FisheyeIntrinsics {
  int width = 346, height = 260;
  double k2 = 0.0, k3 = 0.0, k4 = 0.0, k5 = 0.0;
  double mu = 200.0, mv = 200.0, u0 = 173.0, v0 = 130.0;
};

inline std::shared_ptr<KannalaBrandtCamera> makeFisheye(const FisheyeIntrinsics& in) {
  KannalaBrandtCamera::Params p;
  p.width = in.width;
  p.height = in.height;
  p.k2 = in.k2;
  p.k3 = in.k3;
  p.k4 = in.k4;
  p.k5 = in.k5;
  p.mu = in.mu;
  p.mv = in.mv;
  p.u0 = in.u0;
  p.v0 = in.v0;
  return std::make_shared<KannalaBrandtCamera>(p);
}

}  // namespace test
}  // namespace e2vins
