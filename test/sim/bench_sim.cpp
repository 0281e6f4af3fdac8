// bench_sim: times a 60 s ecmd-layout sequence with events (target:
// under 3 minutes on a 2-core machine). Usage: bench_sim [OUT_DIR] [DURATION].
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "/tmp/e2vins_bench_sim";
  const std::string duration = argc > 2 ? argv[2] : "60";
  const std::string cmd = std::string("'") + E2VINS_SIM_BINARY + "' --layout ecmd --level high --seed 1 --duration " +
                          duration + " --out '" + out + "' --threads 2";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rc != 0) {
    std::fprintf(stderr, "bench_sim: e2vins_sim failed (exit status %d)\n", rc);
    return 1;
  }
  std::printf("e2vins_sim: %s s ecmd sequence in %.1f s\n", duration.c_str(), s);
  return 0;
}
