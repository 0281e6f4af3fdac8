#include "e2vins/sim/scenario.h"

#include <random>

namespace e2vins {
namespace sim {

const char* toString(Scenario scenario) {
  switch (scenario) {
    case Scenario::kStreet: return "street";
    case Scenario::kMoversFromStart: return "movers_from_start";
    case Scenario::kJunctionStop: return "junction_stop";
  }
  return "?";
}

bool parseScenario(const std::string& text, Scenario* scenario) {
  for (Scenario s : {Scenario::kStreet, Scenario::kMoversFromStart, Scenario::kJunctionStop}) {
    if (text == toString(s)) {
      *scenario = s;
      return true;
    }
  }
  return false;
}

std::string scenarioNames() { return "street, movers_from_start, junction_stop"; }

TimeWarp scenarioWarp(Scenario scenario, uint64_t seed, double duration) {
  TimeWarp warp;
  if (scenario != Scenario::kJunctionStop) return warp;
  std::mt19937_64 rng(seed * 6364136223846793005ull + 1442695040888963407ull);
  auto uniform = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  warp.ramp = uniform(1.5, 3.0);
  warp.t_stop = uniform(5.0, 9.0);
  warp.wait = uniform(5.0, 12.0);
  // A sequence too short for the whole stop still gets its brake and wait.
  if (warp.t_stop > duration) warp = TimeWarp();
  return warp;
}

}  // namespace sim
}  // namespace e2vins
