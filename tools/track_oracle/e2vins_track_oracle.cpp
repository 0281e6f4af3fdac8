// e2vins_track_oracle: the estimator on a simulated sequence with the
// simulator's IMU and either KLT tracks (--tracks klt, as e2vins_offline
// would see them) or the true projections of the tracked points (--tracks
// truth, optionally --pixel-noise PX of independent noise), without a bag.
// --out DIR gets groundtruth.txt, config/ and trajectory_tum.txt, ready for
// tools/evaluate DIR. --start S leaves out the first S seconds (another
// sample of the same sequence). Mode off only (no events are simulated).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "track_oracle_run.h"

namespace {

using namespace e2vins::sim;

const char* kUsage =
    "usage: e2vins_track_oracle [--tracks klt|truth] [--pixel-noise PX] [--noise-seed N] [--start S] <e2vins_sim options>";

// Takes this tool's own options out of argv; the rest are the simulator's.
bool parseOracleOptions(int argc, char** argv, TrackOracleOptions* o, std::vector<const char*>* rest,
                        std::string* error) {
  rest->push_back(argv[0]);
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg != "--tracks" && arg != "--pixel-noise" && arg != "--noise-seed" && arg != "--start") {
      rest->push_back(argv[i]);
      continue;
    }
    if (i + 1 >= argc) {
      *error = arg + " needs a value";
      return false;
    }
    const std::string value = argv[++i];
    char* end = nullptr;
    if (arg == "--tracks") {
      if (value != "klt" && value != "truth") {
        *error = "--tracks must be klt or truth, not '" + value + "'";
        return false;
      }
      o->truth_tracks = value == "truth";
    } else if (arg == "--pixel-noise") {
      o->pixel_noise = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0' || !(o->pixel_noise >= 0.0)) {
        *error = "--pixel-noise must be a number >= 0 (px), not '" + value + "'";
        return false;
      }
    } else if (arg == "--start") {
      o->start_s = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0' || !(o->start_s >= 0.0)) {
        *error = "--start must be a number >= 0 (s into the sequence), not '" + value + "'";
        return false;
      }
    } else {
      o->noise_seed = std::strtoull(value.c_str(), &end, 10);
      if (end == value.c_str() || *end != '\0' || value[0] == '-') {
        *error = "--noise-seed must be a non-negative integer, not '" + value + "'";
        return false;
      }
    }
  }
  if (!o->truth_tracks && o->pixel_noise > 0.0) {
    *error = "--pixel-noise applies to --tracks truth only";
    return false;
  }
  return true;
}

int run(int argc, char** argv) {
  TrackOracleOptions options;
  std::vector<const char*> sim_args;
  std::string error;
  if (!parseOracleOptions(argc, argv, &options, &sim_args, &error)) {
    std::fprintf(stderr, "e2vins_track_oracle: %s\n%s\n", error.c_str(), kUsage);
    return 2;
  }
  SimOptions sim;
  bool help = false;
  if (!parseSimOptions(static_cast<int>(sim_args.size()), sim_args.data(), &sim, &help, &error)) {
    std::fprintf(stderr, "e2vins_track_oracle: %s\n%s\n", error.c_str(), kUsage);
    return 2;
  }
  if (help) {
    std::printf("%s\n\nSimulator options (--stereo and the event options do not apply):\n%s\n", kUsage,
                simHelp().c_str());
    return 0;
  }
  if (options.start_s >= sim.duration) {
    std::fprintf(stderr, "e2vins_track_oracle: --start %.3f is not before the end of the sequence (--duration %.3f)\n",
                 options.start_s, sim.duration);
    return 2;
  }
  if (sim.stereo) {
    std::fprintf(stderr, "e2vins_track_oracle: --stereo is not supported (mono tracks only)\n");
    return 2;
  }
  const TrackOracleResult result = runTrackOracle(sim, options, [&](double t) {
    std::fprintf(stderr, "\re2vins_track_oracle: %5.1f / %.1f s", t, sim.duration);
    std::fflush(stderr);
  });
  std::fprintf(stderr, "\ne2vins_track_oracle: %zu frames to the estimator, %s, %lu reset(s)", result.frames,
               result.initialized ? "initialized" : "NOT initialized", static_cast<unsigned long>(result.resets));
  if (options.truth_tracks) std::fprintf(stderr, ", %zu observations without a true point dropped", result.observations_dropped);
  std::fprintf(stderr, "\nevaluate with: tools/evaluate %s\n", sim.out_dir.c_str());
  return result.initialized ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "e2vins_track_oracle: %s\n", e.what());
    return 1;
  }
}
