#include "e2vins/sim/options.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

namespace e2vins {
namespace sim {

EventSynthesisConfig SimOptions::defaultSimEventConfig() {
  EventSynthesisConfig c;
  // Thresholds of 0.35 keep the event rate around or below 1 Mev/s at
  // DAVIS346 size on the textured street.
  c.threshold_pos = 0.35;
  c.threshold_neg = 0.35;
  c.threshold_sigma = 0.03;
  c.refractory_period = 5e-4;
  c.shot_noise_rate = 0.1;
  c.leak_rate = 0.05;
  c.log_eps = 1e-3;
  c.seed = 1;
  return c;
}

std::string simUsage() {
  return "usage: e2vins_sim --layout {ecmd,viode} --level {none,low,mid,high} --seed N --duration SECONDS "
         "--out DIR [--motion {street,rotation}] [--scenario {street,movers_from_start,junction_stop,stop_and_go}] "
         "[--imu-noise-free] [--no-events] [--threads N] "
         "[--event-rate HZ] [--stereo] [--profile {car,handheld} [--ideal-timing] [--td S] "
         "[--imu-noise-factor F] [--imu-noise-convention {continuous,per_sample}] [--imu-noise-exact] "
         "[--readout S] [--rolling-shutter-unknown] [--exposure S] [--no-auto-exposure]]";
}

std::string simHelp() {
  // Built from the layouts so that the text cannot drift from them.
  const Layout ecmd = makeLayout(LayoutKind::kEcmd), viode = makeLayout(LayoutKind::kViode);
  char baselines[96];
  std::snprintf(baselines, sizeof(baselines), "%.2f m (ecmd) or %.2f m (viode)", ecmd.stereo_baseline,
                viode.stereo_baseline);
  return simUsage() + "\n  --stereo  also render cam1: cam0's intrinsics, " + baselines +
         " to cam0's right, its own image noise, on " + ecmd.right_image_topic + " (ecmd) or " +
         viode.right_image_topic + " (viode); the config gets num_of_cam 2, cam1.yaml and body_T_cam1. "
         "Events and masks stay cam0's.\n  --scenario  movers_from_start: close crossing traffic (buses, vans, "
         "flat-coloured or textured) in the first seconds; junction_stop: that, then the camera brakes and waits "
         "5-12 s while traffic crosses 5-8 m ahead; stop_and_go: a car, van or bus drives 6-12 m ahead in the "
         "camera's lane and brakes, waits and pulls away with it 2-4 times (1.5-3 s brakes, 1.5-5 s waits), "
         "movers from the start beyond it (street motion only)."
         "\n  --profile handheld  a walking person's camera: per seed a walk (0.5-1.5 m/s, steps, look-around "
         "turns, a standstill at the start and pauses), clock faults (camera-IMU offset td, stamp jitter, dropped "
         "frames, frame-rate drift, irregular IMU), IMU noise stated x0.05-x20 off in either convention, a "
         "10-30 ms rolling shutter, 2-12 ms of motion blur and auto-exposure gain steps; the truth in meta.json. "
         "--ideal-timing, --td, --imu-noise-factor, --imu-noise-convention, --imu-noise-exact (true values) and "
         "--readout (0: global shutter) force a part; "
         "--rolling-shutter-unknown leaves the readout out of the config; --exposure S (0: no blur) and "
         "--no-auto-exposure force the exposure.";
}

namespace {

bool parseNumber(const std::string& text, double* value) {
  errno = 0;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return !text.empty() && end && *end == '\0' && errno == 0 && std::isfinite(*value);
}

bool parseUnsigned(const std::string& text, uint64_t* value) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 19) {
    return false;
  }
  *value = std::strtoull(text.c_str(), nullptr, 10);
  return true;
}

}  // namespace

bool parseSimOptions(int argc, const char* const* argv, SimOptions* o, bool* help, std::string* error) {
  *help = false;
  std::set<std::string> seen;
  auto fail = [error](const std::string& what) {
    *error = "e2vins_sim: " + what;
    return false;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      *help = true;
      return true;
    }
    if (arg == "--imu-noise-free") {
      o->imu_noise_free = true;
      continue;
    }
    if (arg == "--no-events") {
      o->events = false;
      continue;
    }
    if (arg == "--stereo") {
      o->stereo = true;
      continue;
    }
    if (arg == "--ideal-timing" || arg == "--imu-noise-exact" || arg == "--rolling-shutter-unknown" ||
        arg == "--no-auto-exposure") {
      seen.insert(arg);
      if (arg == "--ideal-timing") o->handheld.ideal_timing = true;
      if (arg == "--rolling-shutter-unknown") o->handheld.rolling_shutter_known = false;
      if (arg == "--no-auto-exposure") o->handheld.auto_exposure = false;
      continue;
    }
    static const std::set<std::string> with_value = {"--layout", "--level",   "--seed",    "--duration",  "--out",
                                                     "--motion", "--threads", "--event-rate", "--scenario",
                                                     "--profile", "--td", "--imu-noise-factor",
                                                     "--imu-noise-convention", "--readout", "--exposure"};
    if (!with_value.count(arg)) return fail("unknown argument '" + arg + "' (" + simUsage() + ")");
    if (i + 1 >= argc) return fail(arg + " needs a value");
    const std::string value = argv[++i];
    seen.insert(arg);
    if (arg == "--layout") {
      if (!parseLayout(value, &o->layout)) return fail("--layout must be ecmd or viode, got '" + value + "'");
    } else if (arg == "--level") {
      if (!parseDynamicLevel(value, &o->level)) {
        return fail("--level must be none, low, mid or high, got '" + value + "'");
      }
    } else if (arg == "--seed") {
      if (!parseUnsigned(value, &o->seed)) return fail("--seed must be a non-negative integer, got '" + value + "'");
    } else if (arg == "--duration") {
      if (!parseNumber(value, &o->duration) || o->duration <= 0.0 || o->duration > 3600.0) {
        return fail("--duration must be a number of seconds in (0, 3600], got '" + value + "'");
      }
    } else if (arg == "--out") {
      o->out_dir = value;
      if (value.empty()) return fail("--out must not be empty");
    } else if (arg == "--motion") {
      if (value == "street") {
        o->motion = MotionKind::kStreet;
      } else if (value == "rotation") {
        o->motion = MotionKind::kRotation;
      } else {
        return fail("--motion must be street or rotation, got '" + value + "'");
      }
    } else if (arg == "--scenario") {
      if (!parseScenario(value, &o->scenario)) {
        return fail("--scenario must be one of " + scenarioNames() + ", got '" + value + "'");
      }
    } else if (arg == "--threads") {
      double n = 0;
      if (!parseNumber(value, &n) || n < 1 || n > 64 || n != std::floor(n)) {
        return fail("--threads must be an integer in [1, 64], got '" + value + "'");
      }
      o->threads = static_cast<int>(n);
    } else if (arg == "--event-rate") {
      double hz = 0;
      if (!parseNumber(value, &hz) || hz < 20.0 || hz > 5000.0) {
        return fail("--event-rate must be a rate in [20, 5000] Hz, got '" + value + "'");
      }
      o->event_sample_rate = hz;
    } else if (arg == "--profile") {
      if (!parseProfile(value, &o->profile)) return fail("--profile must be car or handheld, got '" + value + "'");
    } else if (arg == "--td") {
      double td = 0;
      if (!parseNumber(value, &td) || std::abs(td) > 0.5) {
        return fail("--td must be a time offset in [-0.5, 0.5] s, got '" + value + "'");
      }
      o->handheld.td = td;
    } else if (arg == "--imu-noise-factor") {
      double f = 0;
      if (!parseNumber(value, &f) || f < 1e-3 || f > 1e3) {
        return fail("--imu-noise-factor must be in [0.001, 1000], got '" + value + "'");
      }
      o->handheld.imu_noise_factor = f;
    } else if (arg == "--imu-noise-convention") {
      ImuNoiseConvention c;
      if (!parseImuNoiseConvention(value, &c)) {
        return fail("--imu-noise-convention must be continuous or per_sample, got '" + value + "'");
      }
      o->handheld.imu_noise_convention = c;
    } else if (arg == "--readout") {
      double r = 0;
      if (!parseNumber(value, &r) || r < 0.0 || r > 0.1) {
        return fail("--readout must be a readout time in [0, 0.1] s, got '" + value + "'");
      }
      o->handheld.readout = r;
    } else if (arg == "--exposure") {
      double e = 0;
      if (!parseNumber(value, &e) || e < 0.0 || e > 0.05) {
        return fail("--exposure must be an exposure time in [0, 0.05] s, got '" + value + "'");
      }
      o->handheld.exposure_time = e;
    }
  }
  for (const char* required : {"--layout", "--level", "--seed", "--duration", "--out"}) {
    if (!seen.count(required)) return fail(std::string("missing ") + required + " (" + simUsage() + ")");
  }
  if (o->profile == Profile::kHandheld) {
    if (seen.count("--motion")) return fail("--motion does not apply to --profile handheld (it walks)");
    if (o->scenario == Scenario::kJunctionStop || o->scenario == Scenario::kStopAndGo) {
      return fail(std::string("--scenario ") + toString(o->scenario) +
                  " needs --profile car (the handheld walk has its own pauses)");
    }
    o->motion = MotionKind::kHandheld;
    if (seen.count("--imu-noise-exact")) {
      if (seen.count("--imu-noise-factor")) return fail("--imu-noise-exact and --imu-noise-factor exclude each other");
      o->handheld.imu_noise_factor = 1.0;
      if (!o->handheld.imu_noise_convention) o->handheld.imu_noise_convention = ImuNoiseConvention::kContinuous;
    }
  } else {
    for (const char* handheld_only : {"--ideal-timing", "--td", "--imu-noise-factor", "--imu-noise-convention",
                                      "--imu-noise-exact", "--readout", "--rolling-shutter-unknown", "--exposure",
                                      "--no-auto-exposure"}) {
      if (seen.count(handheld_only)) return fail(std::string(handheld_only) + " needs --profile handheld");
    }
  }
  if (o->scenario != Scenario::kStreet && o->motion == MotionKind::kRotation) {
    return fail(std::string("--scenario ") + toString(o->scenario) + " needs --motion street");
  }
  o->events_config.seed = static_cast<unsigned>(o->seed * 2 + 1);
  if (o->layout == LayoutKind::kViode) {
    // 3.6x the pixels of a DAVIS346 at a finer footprint: a higher threshold
    // keeps the VIODE-layout event stream (and bag) within a few Mev/s.
    o->events_config.threshold_pos = o->events_config.threshold_neg = 0.5;
  }
  return true;
}

}  // namespace sim
}  // namespace e2vins
