// The pieces that let the estimator run beside the front ends: the serial
// worker (order, waiting, failures) and the motion hint taken from a
// snapshot one frame old.
#include <gtest/gtest.h>

#include <atomic>
#include <algorithm>
#include <chrono>
#include <functional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "e2vins/common/camera_model.h"
#include "e2vins/system/motion_snapshot.h"
#include "e2vins/system/serial_worker.h"
#include "test_cameras.h"

namespace e2vins {
namespace {

class SerialWorkerModes : public ::testing::TestWithParam<bool> {};

TEST_P(SerialWorkerModes, RunsJobsInSubmissionOrder) {
  std::vector<int> order;
  {
    SerialWorker worker(GetParam());
    for (int i = 0; i < 200; ++i)
      worker.submit([&order, i] {
        if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        order.push_back(i);
      });
    worker.waitIdle();
    ASSERT_EQ(order.size(), 200u);
    for (int i = 0; i < 200; ++i) EXPECT_EQ(order[i], i);
  }
}

TEST_P(SerialWorkerModes, RethrowsAJobsFailureOnceAndKeepsRunning) {
  SerialWorker worker(GetParam());
  int ran = 0, failures = 0;
  auto attempt = [&](const std::function<void()>& call) {
    try {
      call();
    } catch (const std::runtime_error& e) {
      ++failures;
      EXPECT_STREQ(e.what(), "job failed");
    }
  };
  attempt([&] { worker.submit([] { throw std::runtime_error("job failed"); }); });
  attempt([&] { worker.submit([&ran] { ++ran; }); });
  attempt([&] { worker.waitIdle(); });
  attempt([&] { worker.waitIdle(); });
  EXPECT_EQ(failures, 1);
  EXPECT_EQ(ran, 1);
}

TEST_P(SerialWorkerModes, DestructorFinishesQueuedJobs) {
  std::atomic<int> ran{0};
  {
    SerialWorker worker(GetParam());
    for (int i = 0; i < 20; ++i)
      worker.submit([&ran] {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        ++ran;
      });
  }
  EXPECT_EQ(ran.load(), 20);
}

INSTANTIATE_TEST_SUITE_P(InlineAndBackground, SerialWorkerModes, ::testing::Values(false, true));

TEST(SerialWorker, BackgroundJobsRunBesideTheCaller) {
  SerialWorker worker(true);
  ASSERT_TRUE(worker.background());
  std::atomic<bool> release{false}, started{false};
  worker.submit([&] {
    started = true;
    while (!release) std::this_thread::yield();
  });
  worker.submit([] {});
  // Two unfinished jobs: waiting for at most two returns at once although
  // the first job blocks until the caller releases it.
  worker.waitUntilUnfinished(2);
  while (!started) std::this_thread::yield();
  release = true;
  worker.waitIdle();
}

TEST(SerialWorker, InlineJobsRunInSubmit) {
  SerialWorker worker(false);
  EXPECT_FALSE(worker.background());
  int ran = 0;
  worker.submit([&ran] { ++ran; });
  EXPECT_EQ(ran, 1);
}

// Camera looking along body +z (identity extrinsic), landmarks on a plane.
MotionSnapshot forwardMotionSnapshot(double plane_depth, double speed) {
  MotionSnapshot s;
  s.initialized = true;
  s.pose.t = 10.0;
  s.pose.p = Eigen::Vector3d(0.5, -0.2, 1.0);
  s.pose.q = Eigen::Quaterniond::Identity();
  s.velocity = Eigen::Vector3d(0, 0, speed);
  for (int i = -3; i <= 3; ++i)
    for (int j = -2; j <= 2; ++j) {
      s.landmarks.push_back(s.pose.p + Eigen::Vector3d(0.4 * i, 0.3 * j, plane_depth));
      s.static_landmark.push_back(true);
    }
  return s;
}

std::shared_ptr<CameraModel> pinhole() {
  test::PinholeIntrinsics in;
  in.width = 640;
  in.height = 480;
  in.fx = in.fy = 400.0;
  in.cx = 320.0;
  in.cy = 240.0;
  return test::makePinhole(in);
}

TEST(MotionHint, MovesTheSnapshotPoseOnToTheFrameTime) {
  const MotionSnapshot snapshot = forwardMotionSnapshot(6.0, 2.0);
  const auto camera = pinhole();
  MotionHint at_snapshot, later;
  ASSERT_TRUE(motionHintAt(snapshot, camera.get(), snapshot.pose.t, &at_snapshot));
  ASSERT_TRUE(motionHintAt(snapshot, camera.get(), snapshot.pose.t + 0.1, &later));
  EXPECT_NEAR(at_snapshot.median_depth, 6.0, 1e-12);
  EXPECT_NEAR(later.median_depth, 6.0 - 2.0 * 0.1, 1e-12);
  EXPECT_NEAR((later.body_velocity - Eigen::Vector3d(0, 0, 2.0)).norm(), 0.0, 1e-12);
  ASSERT_EQ(later.feature_depths.size(), snapshot.landmarks.size());
  // Pixels spread out as the camera closes in: the landmark at (0.4*3, 0.3*2)
  // projects to fx * X / Z from the centre.
  double max_u = 0;
  for (const FeatureDepth& f : later.feature_depths) {
    EXPECT_NEAR(f.depth, 5.8, 1e-12);
    max_u = std::max(max_u, f.u);
  }
  EXPECT_NEAR(max_u, 320.0 + 400.0 * 1.2 / 5.8, 1e-9);
  // Times before the snapshot are not moved back.
  MotionHint earlier;
  ASSERT_TRUE(motionHintAt(snapshot, camera.get(), snapshot.pose.t - 0.1, &earlier));
  EXPECT_NEAR(earlier.median_depth, 6.0, 1e-12);
}

TEST(MotionHint, DynamicLandmarksGiveNoPixelDepthAndFewLandmarksNoHint) {
  MotionSnapshot snapshot = forwardMotionSnapshot(6.0, 0.0);
  const auto camera = pinhole();
  for (size_t i = 0; i < snapshot.static_landmark.size(); i += 2) snapshot.static_landmark[i] = false;
  MotionHint hint;
  ASSERT_TRUE(motionHintAt(snapshot, camera.get(), snapshot.pose.t, &hint));
  EXPECT_EQ(hint.feature_depths.size(), snapshot.landmarks.size() / 2);
  snapshot.landmarks.resize(4);
  snapshot.static_landmark.resize(4);
  EXPECT_FALSE(motionHintAt(snapshot, camera.get(), snapshot.pose.t, &hint));
  MotionSnapshot uninitialized;
  EXPECT_FALSE(motionHintAt(uninitialized, camera.get(), 0.0, &hint));
}

}  // namespace
}  // namespace e2vins
