// The stop_and_go scenario: 2-4 disjoint standstills drawn from the seed,
// the body at rest in every wait with exact derivatives and IMU through the
// ramps, a lead vehicle that keeps 5-14 m ahead in the camera's lane and a
// bounded part of the image, and junction_stop's single stop unchanged by the
// trajectory's generalization to several stops.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "e2vins/sim/imu_synth.h"
#include "e2vins/sim/options.h"
#include "e2vins/sim/renderer.h"
#include "e2vins/sim/scenario.h"
#include "e2vins/sim/scene.h"
#include "e2vins/sim/sequence.h"
#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace sim {
namespace {

constexpr uint64_t kSeed = 12;        // two stops within kDuration
constexpr double kDuration = 22.0;  // s

SimOptions stopAndGoRun(LayoutKind layout) {
  SimOptions o;
  o.layout = layout;
  o.level = DynamicLevel::kHigh;
  o.seed = kSeed;
  o.duration = kDuration;
  o.scenario = Scenario::kStopAndGo;
  o.events = false;
  o.imu_noise_free = true;
  o.threads = 2;
  return o;
}

size_t leadIndex(const Scene& scene) {
  size_t found = scene.agents.size();
  for (size_t k = 0; k < scene.agents.size(); ++k) {
    const std::string& kind = scene.agents[k].kind;
    if (kind.size() > 5 && kind.compare(kind.size() - 5, 5, "_lead") == 0) {
      EXPECT_EQ(found, scene.agents.size()) << "a second lead vehicle";
      found = k;
    }
  }
  return found;
}

TEST(StopAndGo, StopsAreDrawnInTheirRangesAndDoNotOverlap) {
  int with_count[5] = {0, 0, 0, 0, 0};
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const std::vector<TimeWarp> stops = scenarioStops(Scenario::kStopAndGo, seed, 200.0);
    ASSERT_GE(stops.size(), 2u) << "seed " << seed;
    ASSERT_LE(stops.size(), 4u) << "seed " << seed;
    ++with_count[stops.size()];
    EXPECT_GE(stops.front().windowStart(), 3.0);  // the camera drives first: it can initialize
    EXPECT_LE(stops.front().windowStart(), 6.0);
    for (size_t k = 0; k < stops.size(); ++k) {
      const TimeWarp& w = stops[k];
      EXPECT_GE(w.ramp, 1.5);
      EXPECT_LE(w.ramp, 3.0);
      EXPECT_GE(w.wait, 1.5);
      EXPECT_LE(w.wait, 5.0);
      if (k > 0) {
        EXPECT_GE(w.windowStart(), stops[k - 1].windowEnd() + 1.5) << "seed " << seed;
      }
    }
    // A shorter sequence keeps the stops that end within it, in the same place.
    const std::vector<TimeWarp> fit = scenarioStops(Scenario::kStopAndGo, seed, 20.0);
    size_t expected = 0;
    while (expected < stops.size() && stops[expected].windowEnd() <= 20.0) ++expected;
    ASSERT_EQ(fit.size(), expected) << "seed " << seed;
    for (size_t k = 0; k < fit.size(); ++k) EXPECT_EQ(fit[k].t_stop, stops[k].t_stop);
  }
  EXPECT_GT(with_count[2], 0);
  EXPECT_GT(with_count[3], 0);
  EXPECT_GT(with_count[4], 0);
  Scenario s;
  ASSERT_TRUE(parseScenario("stop_and_go", &s));
  EXPECT_EQ(s, Scenario::kStopAndGo);
  EXPECT_NE(scenarioNames().find("stop_and_go"), std::string::npos);
}

TEST(StopAndGo, TrajectoryRejectsOverlappingStops) {
  TimeWarp a, b;
  a.t_stop = 5.0;
  a.wait = 2.0;
  a.ramp = 2.0;  // window [3, 9]
  b = a;
  b.t_stop = 10.0;  // window [8, 14]
  const Eigen::Matrix3d nominal = Eigen::Matrix3d::Identity();
  EXPECT_THROW(Trajectory(MotionKind::kStreet, nominal, 1, {a, b}), std::invalid_argument);
  EXPECT_THROW(Trajectory(MotionKind::kStreet, nominal, 1, {b, a}), std::invalid_argument);
  b.t_stop = 11.0;  // window [9, 15]: touching is fine
  EXPECT_NO_THROW(Trajectory(MotionKind::kStreet, nominal, 1, {a, b}));
}

// The values of scenarioWarp(kJunctionStop, seed, 30) printed (%.17g) by the
// simulator of commit 424134f, before trajectories could hold several stops.
TEST(StopAndGo, JunctionStopKeepsItsSingleStop) {
  struct Expected {
    uint64_t seed;
    double t_stop, wait, ramp;
  };
  for (const Expected& e : {Expected{7, 7.4732841542591899, 7.8590852830671309, 1.9316671084209676},
                            Expected{42, 5.058582082120167, 7.1280288115739472, 1.936417327917574},
                            Expected{1003, 7.6159781245568556, 11.73776741342709, 2.6121850882051554}}) {
    const std::vector<TimeWarp> stops = scenarioStops(Scenario::kJunctionStop, e.seed, 30.0);
    ASSERT_EQ(stops.size(), 1u) << "seed " << e.seed;
    EXPECT_EQ(stops[0].t_stop, e.t_stop) << "seed " << e.seed;
    EXPECT_EQ(stops[0].wait, e.wait) << "seed " << e.seed;
    EXPECT_EQ(stops[0].ramp, e.ramp) << "seed " << e.seed;
    // A lone stop is evaluated as that TimeWarp itself, bit for bit.
    const Trajectory traj(MotionKind::kStreet, Eigen::Matrix3d::Identity(), e.seed, stops);
    for (double t : {1.0, e.t_stop - 0.5 * e.ramp, e.t_stop + 1.0, e.t_stop + e.wait + 0.3, 29.0}) {
      EXPECT_EQ(traj.clock().tau(t), stops[0].tau(t));
      EXPECT_EQ(traj.clock().rate(t), stops[0].rate(t));
      EXPECT_EQ(traj.clock().rateDot(t), stops[0].rateDot(t));
    }
  }
  EXPECT_TRUE(scenarioStops(Scenario::kJunctionStop, 7, 7.0).empty());  // the stop would start after the end
}

// Midpoint integration of a noise-free IMU at 200 Hz from the true state at t0.
BodyState integrateNoiseFreeImu(const Trajectory& traj, double t0, double t1) {
  ImuNoise noise;
  ImuSynthesizer imu(noise, 3, /*noise_free=*/true);
  const Eigen::Vector3d g(0, 0, -noise.g_norm);
  const double dt = 1.0 / noise.rate;
  BodyState s = traj.at(t0);
  ImuSample prev = imu.measure(s);
  const int steps = static_cast<int>(std::lround((t1 - t0) / dt));
  for (int k = 1; k <= steps; ++k) {
    const ImuSample cur = imu.measure(traj.at(t0 + k * dt));
    const Eigen::Vector3d dw = 0.5 * (prev.gyr + cur.gyr) * dt;
    const Eigen::Quaterniond q_next =
        (s.q * Eigen::Quaterniond(Eigen::AngleAxisd(dw.norm(), dw.norm() > 0 ? dw.normalized() : dw))).normalized();
    const Eigen::Vector3d a = 0.5 * (s.q * prev.acc + q_next * cur.acc) + g;
    s.p += s.v * dt + 0.5 * a * dt * dt;
    s.v += a * dt;
    s.q = q_next;
    prev = cur;
  }
  s.t = t0 + steps * dt;
  return s;
}

class StopAndGoLayout : public ::testing::TestWithParam<LayoutKind> {};

TEST_P(StopAndGoLayout, BodyRestsInEveryWaitAndItsImuIsExactThroughTheRamps) {
  const SequenceGenerator gen(stopAndGoRun(GetParam()));
  const Trajectory& traj = gen.trajectory();
  const std::vector<TimeWarp>& stops = traj.stops();
  ASSERT_GE(stops.size(), 2u);
  for (const TimeWarp& w : stops) {
    const Eigen::Vector3d rest = traj.at(w.t_stop).p;
    for (double t = w.t_stop; t <= w.resumeTime(); t += 0.1) {
      const BodyState s = traj.at(t);
      EXPECT_LT(s.v.norm(), 1e-12) << "t = " << t;
      EXPECT_LT(s.a.norm(), 1e-12) << "t = " << t;
      EXPECT_LT(s.omega.norm(), 1e-12) << "t = " << t;
      EXPECT_LT((s.p - rest).norm(), 1e-9) << "t = " << t;
    }
    EXPECT_GT(traj.at(w.windowStart()).v.x(), 2.5);  // it was driving, and drives again
    EXPECT_GT(traj.at(w.windowEnd()).v.x(), 2.5);
    // Central differences of the analytic trajectory against its v, a and omega
    // through the brake, the stop, the start and the pull-away.
    const double h = 1e-5;
    for (double u : {0.02, 0.3, 0.5, 0.7, 0.98}) {
      for (double t : {w.windowStart() + u * w.ramp, w.t_stop, w.resumeTime(), w.resumeTime() + u * w.ramp}) {
        const BodyState s = traj.at(t), sp = traj.at(t + h), sm = traj.at(t - h);
        EXPECT_LT(((sp.p - sm.p) / (2 * h) - s.v).norm(), 1e-6) << "t = " << t;
        EXPECT_LT(((sp.v - sm.v) / (2 * h) - s.a).norm(), 1e-4) << "t = " << t;
        const Eigen::AngleAxisd d(s.q.conjugate() * sp.q), d0(sm.q.conjugate() * s.q);
        const Eigen::Vector3d w_fd = 0.5 * (d.angle() * d.axis() + d0.angle() * d0.axis()) / h;
        EXPECT_LT((w_fd - s.omega).norm(), 1e-5) << "t = " << t;
      }
    }
  }
  // A noise-free IMU integrated from before the first brake to after the
  // last pull-away lands on the truth.
  const double t0 = stops.front().windowStart() - 0.5, t1 = stops.back().windowEnd() + 0.5;
  const BodyState integrated = integrateNoiseFreeImu(traj, t0, t1);
  const BodyState truth = traj.at(integrated.t);
  std::printf("IMU over %.1f s and %zu stops: %.2e m, %.2e m/s off\n", t1 - t0, stops.size(),
              (integrated.p - truth.p).norm(), (integrated.v - truth.v).norm());
  EXPECT_LT((integrated.p - truth.p).norm(), 0.02);
  EXPECT_LT((integrated.v - truth.v).norm(), 0.01);
  EXPECT_LT(Eigen::AngleAxisd(integrated.q.conjugate() * truth.q).angle(), 1e-3);
  EXPECT_GT((truth.p - traj.at(t0).p).norm(), 20.0);  // it did travel
}

// The lead keeps its lane and a 5-14 m gap (rear to body), waits with the
// camera, and nothing else in the scene drives through it.
TEST_P(StopAndGoLayout, LeadVehicleKeepsItsGapAndStopsWithTheCamera) {
  const SequenceGenerator gen(stopAndGoRun(GetParam()));
  const Scene& scene = gen.scene();
  const Trajectory& traj = gen.trajectory();
  const size_t lead_k = leadIndex(scene);
  ASSERT_LT(lead_k, scene.agents.size());
  const Agent& lead = scene.agents[lead_k];
  double gap_min = 1e9, gap_max = -1e9;
  for (double t = 0.0; t <= kDuration; t += 0.02) {
    const Eigen::Vector3d body = traj.at(t).p, c = lead.center(t);
    const double gap = c.x() - lead.half_size.x() - body.x();
    gap_min = std::min(gap_min, gap);
    gap_max = std::max(gap_max, gap);
    EXPECT_LT(std::abs(c.y() - body.y()), 1.0) << "t = " << t;  // the camera's lane
    EXPECT_EQ(traj.clock().stoppedAt(t), lead.speed(t) == 0.0) << "t = " << t;
    for (size_t k = 0; k < scene.agents.size(); ++k) {
      if (k == lead_k) continue;
      const Agent& a = scene.agents[k];
      const Eigen::Vector3d apart = (a.center(t) - c).cwiseAbs() - a.half_size - lead.half_size;
      EXPECT_FALSE(apart.x() < 0.0 && apart.y() < 0.0) << a.kind << " runs into the lead at t = " << t;
    }
  }
  std::printf("%s: gap to the lead (%s) %.2f-%.2f m\n", toString(GetParam()), lead.kind.c_str(), gap_min, gap_max);
  EXPECT_GE(gap_min, 5.0);
  EXPECT_LE(gap_max, 14.0);
  EXPECT_GT(gap_max - gap_min, 1.0);  // it drifts: not rigid with the camera
}

struct LeadInImage {
  double fraction = 0.0;       // of the image's pixels
  double mask_share = 0.0;     // of the motion mask's pixels (0 when nothing moves)
  Eigen::Vector2d centroid{0, 0};  // pixels
};

LeadInImage leadInImage(const SequenceGenerator& gen, const Renderer& renderer, size_t lead_k, double t) {
  RenderOutput out;
  renderer.render(gen.scene(), gen.trajectory().at(t), &out, 2);
  const cv::Mat mask = Renderer::movingMask(gen.scene(), out, t);
  LeadInImage r;
  size_t lead_pixels = 0, lead_masked = 0;
  for (int y = 0; y < out.object.rows; ++y) {
    for (int x = 0; x < out.object.cols; ++x) {
      if (out.object.at<int16_t>(y, x) != static_cast<int16_t>(lead_k)) continue;
      ++lead_pixels;
      lead_masked += mask.at<uint8_t>(y, x) != 0;
      r.centroid += Eigen::Vector2d(x, y);
    }
  }
  if (lead_pixels) r.centroid /= static_cast<double>(lead_pixels);
  r.fraction = lead_pixels / static_cast<double>(out.object.total());
  const int masked = cv::countNonZero(mask);
  r.mask_share = masked ? lead_masked / static_cast<double>(masked) : 0.0;
  return r;
}

// Rendered every 0.25 s: the lead is always in view, a sizeable box near the
// middle that barely moves, masked while it drives and not while it waits.
TEST_P(StopAndGoLayout, LeadVehicleFillsABoundedPartOfTheImage) {
  const SequenceGenerator gen(stopAndGoRun(GetParam()));
  const size_t lead_k = leadIndex(gen.scene());
  ASSERT_LT(lead_k, gen.scene().agents.size());
  const Agent& lead = gen.scene().agents[lead_k];
  const Renderer renderer(gen.camera(), gen.layout().body_T_cam);
  const double width = gen.layout().camera.width, height = gen.layout().camera.height;
  double fraction_sum = 0.0, share_sum = 0.0, fraction_min = 1.0;
  int frames = 0, moving_frames = 0;
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (double t = 0.0; t <= kDuration; t += 0.25) {
    const LeadInImage seen = leadInImage(gen, renderer, lead_k, t);
    ++frames;
    fraction_sum += seen.fraction;
    fraction_min = std::min(fraction_min, seen.fraction);
    lo = lo.cwiseMin(seen.centroid);
    hi = hi.cwiseMax(seen.centroid);
    if (lead.speed(t) > kMovingSpeed) {
      ++moving_frames;
      share_sum += seen.mask_share;
      EXPECT_GT(seen.mask_share, 0.0) << "t = " << t;
    } else {
      EXPECT_EQ(seen.mask_share, 0.0) << "t = " << t;  // standing, it is no mover in the mask
    }
  }
  const double fraction_mean = fraction_sum / frames;
  std::printf("%s: the lead (%s) covers %.1f %% of the image on average (%.1f %% at least), %.1f %% of the "
              "mask pixels while it moves; its centroid stays in x %.0f-%.0f, y %.0f-%.0f of %.0fx%.0f px\n",
              toString(GetParam()), lead.kind.c_str(), 100.0 * fraction_mean, 100.0 * fraction_min,
              100.0 * share_sum / std::max(1, moving_frames), lo.x(), hi.x(), lo.y(), hi.y(), width, height);
  EXPECT_GT(moving_frames, frames / 3);
  EXPECT_GT(fraction_min, 0.005);  // always in view
  EXPECT_GT(fraction_mean, 0.01);  // and sizeable
  EXPECT_LT(fraction_mean, 0.5);   // but not the whole view
  EXPECT_GT(share_sum / std::max(1, moving_frames), 0.1);  // a good part of what the mask marks
  EXPECT_GT(lo.x(), 0.2 * width);  // near the middle ...
  EXPECT_LT(hi.x(), 0.8 * width);
  EXPECT_GT(lo.y(), 0.2 * height);
  EXPECT_LT(hi.y(), 0.8 * height);
  EXPECT_LT(hi.x() - lo.x(), 0.4 * width);  // ... and moving no more than the camera's sway turns it
}

INSTANTIATE_TEST_SUITE_P(Layouts, StopAndGoLayout, ::testing::Values(LayoutKind::kEcmd, LayoutKind::kViode),
                         [](const ::testing::TestParamInfo<LayoutKind>& info) {
                           return std::string(toString(info.param));
                         });

TEST(StopAndGo, NeedsTheCarDrivingTheStreet) {
  auto parse = [](std::vector<const char*> extra, std::string* error) {
    std::vector<const char*> argv = {"e2vins_sim", "--layout", "ecmd", "--level", "low", "--seed", "1",
                                     "--duration", "10", "--out", "/tmp/x", "--scenario", "stop_and_go"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    SimOptions o;
    bool help = false;
    const bool ok = parseSimOptions(static_cast<int>(argv.size()), argv.data(), &o, &help, error);
    EXPECT_TRUE(!ok || o.scenario == Scenario::kStopAndGo);
    return ok;
  };
  std::string error;
  EXPECT_TRUE(parse({}, &error)) << error;
  EXPECT_FALSE(parse({"--profile", "handheld"}, &error));
  EXPECT_NE(error.find("--scenario stop_and_go needs --profile car"), std::string::npos) << error;
  EXPECT_FALSE(parse({"--motion", "rotation"}, &error));
  EXPECT_NE(error.find("--scenario stop_and_go needs --motion street"), std::string::npos) << error;
  EXPECT_NE(simHelp().find("stop_and_go"), std::string::npos);
}

}  // namespace
}  // namespace sim
}  // namespace e2vins
