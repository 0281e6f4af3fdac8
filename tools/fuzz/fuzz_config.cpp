// libFuzzer target: loadConfig on arbitrary YAML text either returns a config
// that passes validation or throws ConfigError; anything else (another
// exception, a crash, a leak) is a bug. The text goes through a temp file
// because loadConfig reads files, as the nodes do. A valid camera file sits
// beside it so inputs can reach the checks after calibration loading.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "e2vins/common/config.h"

namespace {

const char* const kCamera =
    "%YAML:1.0\n"
    "model_type: PINHOLE\ncamera_name: cam0\nimage_width: 346\nimage_height: 260\n"
    "distortion_parameters:\n   k1: -0.1\n   k2: 0.01\n   p1: 0.0\n   p2: 0.0\n"
    "projection_parameters:\n   fx: 260.0\n   fy: 260.0\n   cx: 173.0\n   cy: 130.0\n";

// One private folder per process, made on first use and removed when the
// process exits normally (libFuzzer's run limits end with exit()).
class WorkDir {
 public:
  WorkDir() {
    char pattern[] = "/tmp/e2vins_fuzz_config_XXXXXX";
    const char* made = mkdtemp(pattern);
    if (!made) std::abort();
    path_ = made;
    std::ofstream(path_ + "/cam0.yaml") << kCamera;
  }
  ~WorkDir() { std::filesystem::remove_all(path_); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

const std::string& workDir() {
  static const WorkDir dir;
  return dir.path();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = workDir() + "/config.yaml";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const e2vins::Config config = e2vins::loadConfig(path);
    e2vins::validateConfig(config);
  } catch (const e2vins::ConfigError& e) {
    if (std::string(e.what()).empty()) std::abort();
  }
  return 0;
}
