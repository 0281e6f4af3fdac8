// Named scenes that drag plain VIO, on top of a dynamic level: each fixes
// what the camera does (a standstill or not) and which movers it meets.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "e2vins/sim/trajectory.h"

namespace e2vins {
namespace sim {

enum class Scenario {
  kStreet,           // the level's traffic only
  kMoversFromStart,  // street plus close crossing traffic (buses among it) in the first seconds
  kJunctionStop,     // movers from the start, then a 5-12 s stop while traffic crosses 5-8 m ahead
  kStopAndGo,        // movers from the start, a lead vehicle 6-12 m ahead, and 2-4 stops behind it
};

const char* toString(Scenario scenario);
bool parseScenario(const std::string& text, Scenario* scenario);
// Every name parseScenario accepts, separated by ", ".
std::string scenarioNames();

// The standstills of a scenario on a sequence of `duration` s, drawn from
// the seed, in time order with disjoint windows (none where the scenario has
// no stop, or the sequence is too short). junction_stop: one stop (braking
// may run past the end); stop_and_go: 2-4, each kept only if it ends
// (cruising again) within the duration.
std::vector<TimeWarp> scenarioStops(Scenario scenario, uint64_t seed, double duration);

}  // namespace sim
}  // namespace e2vins
