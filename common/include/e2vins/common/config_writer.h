// Writes the effective configuration (every key, defaults included) as a
// %YAML:1.0 file that loadConfig reads back to the same values: what a run
// really used, for `e2vins_offline --print-config` and for reproducing it.
#pragma once

#include <string>

#include "e2vins/common/config.h"

namespace e2vins {

std::string configToYaml(const Config& config);

}  // namespace e2vins
