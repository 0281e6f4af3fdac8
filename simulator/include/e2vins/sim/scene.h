// The simulated street: ground plane, two facade planes cut into buildings
// of varying height (with gaps at side streets), static clutter boxes and
// moving agents (cars, pedestrians) that are axis-aligned textured boxes.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "e2vins/sim/scenario.h"
#include "e2vins/sim/texture.h"
#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace sim {

enum class DynamicLevel { kNone, kLow, kMid, kHigh };
const char* toString(DynamicLevel level);
bool parseDynamicLevel(const std::string& text, DynamicLevel* level);

// Piecewise-linear speed over time; distance() integrates it exactly.
class SpeedProfile {
 public:
  struct Knot {
    double t, v;
  };
  SpeedProfile() = default;
  explicit SpeedProfile(std::vector<Knot> knots);
  double speed(double t) const;
  double distance(double t) const;  // metres travelled since t = 0 (negative before)
  const std::vector<Knot>& knots() const { return knots_; }

 private:
  std::vector<Knot> knots_;  // sorted by t; constant speed outside
};

// An agent moves its box centre along a fixed unit direction.
struct Agent {
  std::string kind;  // "car_oncoming", "car_overtaking", "car_crossing", "pedestrian_crossing", "bus_lead", ...
  Eigen::Vector3d half_size = Eigen::Vector3d::Ones();  // world-axis half extents
  Eigen::Vector3d start = Eigen::Vector3d::Zero();      // centre at clock time 0
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  SpeedProfile profile;
  // The clock the profile and the drift run on. stop_and_go's lead vehicle
  // takes the camera's (it brakes, waits and pulls away with the camera);
  // every other agent keeps the true clock (no stops).
  WarpedClock clock;
  // Extra travel along direction (m) on that clock: the lead's gap to the
  // camera wanders. Zero for every other agent.
  SineSum drift;
  int texture = 0;
  float gain = 1.0f;
  Eigen::Vector2f tex_offset = Eigen::Vector2f::Zero();

  Eigen::Vector3d center(double t) const {
    const double u = clock.tau(t);
    return start + direction * (profile.distance(u) + drift.value(u));
  }
  double speed(double t) const {
    const double u = clock.tau(t);
    return (profile.speed(u) + drift.rate(u)) * clock.rate(t);
  }
};

struct StaticBox {
  Eigen::Vector3d lo, hi;
  int texture = 0;
  float gain = 1.0f;
  Eigen::Vector2f tex_offset = Eigen::Vector2f::Zero();
};

struct Building {
  double x0, x1, height;
  float gain;
};

// A pixel shows a "moving" agent when the agent is faster than this (m/s).
constexpr double kMovingSpeed = 0.05;

struct Scene {
  std::vector<Texture> textures;
  int ground_texture = 0;
  int facade_texture[2] = {1, 2};  // left (+y), right (-y)
  double facade_y[2] = {7.5, -8.0};
  double road_half_width = 4.0;
  std::vector<Building> buildings[2];  // sorted by x0, per side
  std::vector<StaticBox> boxes;        // sorted by lo.x
  std::vector<Agent> agents;
  float sky = 0.85f;

  // Builds the world for a trajectory and duration; deterministic from seed.
  // The scenario adds its movers (and a side street at its junction) to the
  // level's; kStreet scenes are those of the level alone.
  static Scene build(DynamicLevel level, uint64_t seed, double duration, const Trajectory& trajectory,
                     Scenario scenario = Scenario::kStreet);

  // Building height at x on a side, or -1 in a gap.
  double facadeHeight(int side, double x) const;
};

}  // namespace sim
}  // namespace e2vins
