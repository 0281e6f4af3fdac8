#include <gtest/gtest.h>

#include "e2vins/feature_tracker/publish_gate.h"

namespace e2vins {
namespace {

int countAdmitted(PublishGate& gate, double rate, double seconds, double jitter = 0.0) {
  int n = 0;
  const int frames = static_cast<int>(seconds * rate + 0.5);
  for (int k = 0; k < frames; ++k) {
    const double t = 100.0 + k / rate + ((k % 2) ? jitter : -jitter);
    n += gate.admit(t);
  }
  return n;
}

TEST(PublishGate, ZeroMeansEveryFrame) {
  PublishGate gate(0.0);
  EXPECT_EQ(countAdmitted(gate, 20.0, 5.0), 100);
}

TEST(PublishGate, HalvesA20HzStreamTo10Hz) {
  PublishGate gate(10.0);
  EXPECT_EQ(countAdmitted(gate, 20.0, 10.0), 100);
}

TEST(PublishGate, JitterDoesNotLowerTheRate) {
  PublishGate gate(10.0);
  EXPECT_NEAR(countAdmitted(gate, 20.0, 10.0, 0.004), 100, 1);
}

TEST(PublishGate, NonMultipleRatesAverageOut) {
  PublishGate gate(10.0);
  EXPECT_NEAR(countAdmitted(gate, 15.0, 10.0), 100, 1);
  PublishGate gate30(10.0);
  EXPECT_NEAR(countAdmitted(gate30, 30.0, 10.0), 100, 1);
}

TEST(PublishGate, SlowerCameraPassesEverything) {
  PublishGate gate(10.0);
  EXPECT_EQ(countAdmitted(gate, 5.0, 10.0), 50);
}

TEST(PublishGate, GapDoesNotCauseABurst) {
  PublishGate gate(10.0);
  countAdmitted(gate, 20.0, 1.0);
  // 3 s later the 20 Hz stream resumes: still every second frame.
  int n = 0;
  for (int k = 0; k < 20; ++k) n += gate.admit(104.0 + 0.05 * k);
  EXPECT_EQ(n, 10);
}

}  // namespace
}  // namespace e2vins
