#include "e2vins/sim/scenario.h"

#include <random>

namespace e2vins {
namespace sim {

const char* toString(Scenario scenario) {
  switch (scenario) {
    case Scenario::kStreet: return "street";
    case Scenario::kMoversFromStart: return "movers_from_start";
    case Scenario::kJunctionStop: return "junction_stop";
    case Scenario::kStopAndGo: return "stop_and_go";
  }
  return "?";
}

bool parseScenario(const std::string& text, Scenario* scenario) {
  for (Scenario s : {Scenario::kStreet, Scenario::kMoversFromStart, Scenario::kJunctionStop, Scenario::kStopAndGo}) {
    if (text == toString(s)) {
      *scenario = s;
      return true;
    }
  }
  return false;
}

std::string scenarioNames() { return "street, movers_from_start, junction_stop, stop_and_go"; }

namespace {

std::vector<TimeWarp> junctionStops(uint64_t seed, double duration) {
  std::mt19937_64 rng(seed * 6364136223846793005ull + 1442695040888963407ull);
  auto uniform = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  TimeWarp warp;
  warp.ramp = uniform(1.5, 3.0);
  warp.t_stop = uniform(5.0, 9.0);
  warp.wait = uniform(5.0, 12.0);
  // A sequence too short for the whole stop still gets its brake and wait.
  if (warp.t_stop > duration) return {};
  return {warp};
}

// Braking starts 3-6 s in (the camera moves first, so it can initialize),
// then each stop is a 1.5-3 s brake, a 1.5-5 s wait and as long a pull-away,
// with 1.5-4 s of cruising before the next brake.
std::vector<TimeWarp> stopAndGoStops(uint64_t seed, double duration) {
  std::mt19937_64 rng(seed * 0xD1342543DE82EF95ull + 0x2545F4914F6CDD1Dull);
  auto uniform = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const int count = 2 + static_cast<int>(uniform(0.0, 2.99));
  std::vector<TimeWarp> stops;
  double brake_from = uniform(3.0, 6.0);
  for (int k = 0; k < count; ++k) {
    TimeWarp stop;
    stop.ramp = uniform(1.5, 3.0);
    stop.wait = uniform(1.5, 5.0);
    stop.t_stop = brake_from + stop.ramp;
    if (stop.windowEnd() > duration) break;  // a stop cut off by the end, and every later one, is dropped
    stops.push_back(stop);
    brake_from = stop.windowEnd() + uniform(1.5, 4.0);
  }
  return stops;
}

}  // namespace

std::vector<TimeWarp> scenarioStops(Scenario scenario, uint64_t seed, double duration) {
  switch (scenario) {
    case Scenario::kJunctionStop: return junctionStops(seed, duration);
    case Scenario::kStopAndGo: return stopAndGoStops(seed, duration);
    case Scenario::kStreet:
    case Scenario::kMoversFromStart: break;
  }
  return {};
}

}  // namespace sim
}  // namespace e2vins
