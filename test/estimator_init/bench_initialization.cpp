// Prints how long monocular initialization takes on the synthetic window
// (11 frames, 200 landmarks, 1 px noise): median and worst of several runs.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "e2vins/estimator/initialization.h"
#include "synthetic_window.h"

int main() {
  using Clock = std::chrono::steady_clock;
  std::vector<double> ms;
  int failures = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    e2vins::test::WindowSpec spec;
    spec.seed = seed;
    spec.pixel_noise = 1.0;
    const e2vins::test::SyntheticWindow w = e2vins::test::makeWindow(spec);
    e2vins::InitResult result;
    std::string reason;
    const auto start = Clock::now();
    const bool ok = e2vins::initializeMonocularVio(w.frames, w.R_bc, w.t_bc, e2vins::InitOptions(),
                                                   &result, &reason);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    failures += !ok;
  }
  std::sort(ms.begin(), ms.end());
  std::printf("bench_initialization: %zu runs, median %.1f ms, max %.1f ms, failures %d\n",
              ms.size(), ms[ms.size() / 2], ms.back(), failures);
  return failures == 0 ? 0 : 1;
}
