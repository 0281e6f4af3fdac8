// Config loader: valid VINS-Fusion style configs load to the right values and
// every kind of bad config fails with one line naming the key and the file.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "e2vins/common/config.h"

namespace e2vins {
namespace {

const char* const kCalib =
    "%YAML:1.0\n---\nmodel_type: PINHOLE\ncamera_name: cam0\nimage_width: 752\nimage_height: 480\n"
    "distortion_parameters:\n   k1: 0.0\n   k2: 0.0\n   p1: 0.0\n   p2: 0.0\n"
    "projection_parameters:\n   fx: 376.0\n   fy: 376.0\n   cx: 376.0\n   cy: 240.0\n";

// Key -> value text of a valid config; tests edit it.
std::map<std::string, std::string> validKeys() {
  return {{"imu", "1"},
          {"num_of_cam", "1"},
          {"imu_topic", "\"/imu0\""},
          {"image0_topic", "\"/cam0/image_raw\""},
          {"output_path", "\"~/e2vins_test_out\""},
          {"cam0_calib", "\"calib/cam0.yaml\""},
          {"image_width", "752"},
          {"image_height", "480"},
          {"body_T_cam0",
           "!!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n   data: [0., 0., 1., 0.05, 1., 0., 0., 0., 0., 1., "
           "0., -0.02, 0., 0., 0., 1.]"},
          {"max_cnt", "120"},
          {"acc_n", "0.08"},
          {"gyr_n", "0.004"},
          {"acc_w", "0.00004"},
          {"gyr_w", "2.0e-6"},
          {"g_norm", "9.81"},
          {"event_topic", "\"/cam0/events\""},
          {"lambda_static", "3.5"}};
}

class ConfigTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir() + "/e2vins_config_" + testing::UnitTest::GetInstance()->current_test_info()->name();
    std::system(("mkdir -p " + dir_ + "/calib").c_str());
    std::ofstream(dir_ + "/calib/cam0.yaml") << kCalib;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::map<std::string, std::string>& keys) {
    const std::string path = dir_ + "/config.yaml";
    std::ofstream out(path);
    out << "%YAML:1.0\n";
    for (const auto& kv : keys) out << kv.first << ": " << kv.second << "\n";
    return path;
  }
  // Loads and expects failure; returns the message.
  std::string expectError(const std::map<std::string, std::string>& keys, const std::string& key) {
    const std::string path = write(keys);
    try {
      loadConfig(path);
    } catch (const ConfigError& e) {
      const std::string message = e.what();
      EXPECT_EQ(e.key(), key) << message;
      EXPECT_NE(message.find(path), std::string::npos) << message;
      EXPECT_NE(message.find(key), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      return message;
    }
    ADD_FAILURE() << "config with bad " << key << " loaded";
    return "";
  }
  std::string dir_;
};

TEST_F(ConfigTest, ValidConfigLoadsItsValues) {
  const Config c = loadConfig(write(validKeys()));
  EXPECT_TRUE(c.use_imu);
  EXPECT_EQ(c.num_of_cam, 1);
  EXPECT_EQ(c.imu_topic, "/imu0");
  EXPECT_EQ(c.image0_topic, "/cam0/image_raw");
  EXPECT_EQ(c.max_cnt, 120);
  EXPECT_EQ(c.min_dist, 30);  // default
  EXPECT_DOUBLE_EQ(c.acc_n, 0.08);
  EXPECT_DOUBLE_EQ(c.gyr_w, 2e-6);
  EXPECT_DOUBLE_EQ(c.lambda_static, 3.5);
  EXPECT_DOUBLE_EQ(c.lambda_event, 4.0);  // default
  EXPECT_EQ(c.dynamicity_mode, DynamicityMode::kEvents);  // default with an event topic
  ASSERT_EQ(c.cameras.size(), 1u);
  EXPECT_EQ(c.cameras[0].calib_file, dir_ + "/calib/cam0.yaml");
  EXPECT_EQ(c.cameras[0].model->typeName(), "PINHOLE");
  EXPECT_DOUBLE_EQ(c.cameras[0].body_T_cam(0, 3), 0.05);
  EXPECT_DOUBLE_EQ(c.cameras[0].body_T_cam(1, 0), 1.0);
  EXPECT_EQ(c.event_calib_file, c.cameras[0].calib_file);
  const char* home = std::getenv("HOME");
  EXPECT_EQ(c.output_path, std::string(home ? home : "") + "/e2vins_test_out");
  EXPECT_TRUE(c.unknown_keys.empty());
}

TEST_F(ConfigTest, RelativeCalibrationResolvesAgainstTheConfigFolderNotTheWorkingDirectory) {
  const std::string path = write(validKeys());
  const std::string old_pwd = std::getenv("PWD") ? std::getenv("PWD") : "";
  ASSERT_EQ(setenv("PWD", "/", 1), 0);
  const Config c = loadConfig(path);
  setenv("PWD", old_pwd.c_str(), 1);
  EXPECT_EQ(c.cameras[0].calib_file, dir_ + "/calib/cam0.yaml");
}

TEST_F(ConfigTest, MissingRequiredKeyIsNamed) {
  for (const std::string key : {"image0_topic", "imu_topic", "cam0_calib", "acc_n", "body_T_cam0", "image_width"}) {
    auto keys = validKeys();
    keys.erase(key);
    EXPECT_NE(expectError(keys, key).find("missing"), std::string::npos);
  }
}

TEST_F(ConfigTest, WrongTypeIsNamed) {
  auto keys = validKeys();
  keys["max_cnt"] = "\"many\"";
  EXPECT_NE(expectError(keys, "max_cnt").find("integer"), std::string::npos);
  keys = validKeys();
  keys["acc_n"] = "\"noisy\"";
  EXPECT_NE(expectError(keys, "acc_n").find("number"), std::string::npos);
  keys = validKeys();
  keys["body_T_cam0"] = "[1, 2, 3]";
  expectError(keys, "body_T_cam0");
  // A declared size far beyond 4x4 is refused before anything is allocated.
  keys["body_T_cam0"] = "!!opencv-matrix\n   rows: 1000000000\n   cols: 4\n   dt: d\n   data: [0.]";
  EXPECT_NE(expectError(keys, "body_T_cam0").find("4x4"), std::string::npos);
}

TEST_F(ConfigTest, OutOfRangeValueIsNamed) {
  const std::map<std::string, std::string> bad = {{"event_momentum", "1.5"},  {"num_of_cam", "3"},
                                                  {"dyn_mask_thresh", "-0.1"}, {"acc_n", "0"},
                                                  {"alternating_converge", "0"}, {"max_cnt", "0"},
                                                  {"lambda_event", "-1"}, {"stereo_min_disparity", "-2"}};
  for (const auto& kv : bad) {
    auto keys = validKeys();
    keys[kv.first] = kv.second;
    EXPECT_NE(expectError(keys, kv.first).find("range"), std::string::npos) << kv.first;
  }
}

TEST_F(ConfigTest, BadRotationInExtrinsicIsRefused) {
  auto keys = validKeys();
  keys["body_T_cam0"] =
      "!!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n   data: [2., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., "
      "0., 0., 0., 1.]";
  expectError(keys, "body_T_cam0");
}

TEST_F(ConfigTest, MissingCalibrationFileIsNamed) {
  auto keys = validKeys();
  keys["cam0_calib"] = "\"nowhere/cam0.yaml\"";
  EXPECT_NE(expectError(keys, "cam0_calib").find("nowhere/cam0.yaml"), std::string::npos);
}

// As VINS-Fusion: the calibration's size wins, with a warning naming both.
TEST_F(ConfigTest, ImageSizeThatDisagreesWithTheCalibrationIsTakenFromIt) {
  auto keys = validKeys();
  keys["image_width"] = "640";
  const Config c = loadConfig(write(keys));
  EXPECT_EQ(c.image_width, 752);
  EXPECT_EQ(c.image_height, 480);
  bool warned = false;
  for (const std::string& w : c.warnings)
    warned |= w.find("640x480") != std::string::npos && w.find("752x480") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST_F(ConfigTest, RollingShutterReadoutIsReadWhenSwitchedOn) {
  auto keys = validKeys();
  keys["rolling_shutter_tr"] = "0.033";
  EXPECT_EQ(loadConfig(write(keys)).rolling_shutter_readout, 0.0);  // rolling_shutter absent: global
  keys["rolling_shutter"] = "1";
  const Config c = loadConfig(write(keys));
  EXPECT_DOUBLE_EQ(c.rolling_shutter_readout, 0.033);
  EXPECT_TRUE(c.unknown_keys.empty());
  keys["rolling_shutter_tr"] = "0.5";
  expectError(keys, "rolling_shutter_tr");
}

TEST_F(ConfigTest, ImuNoiseConventionIsPerSampleUnlessSaidOtherwise) {
  auto keys = validKeys();
  Config c = loadConfig(write(keys));
  EXPECT_EQ(c.imu_noise_convention, ImuNoiseConvention::kPerSample);
  bool warned = false;
  for (const std::string& w : c.warnings) warned |= w.find("per sample") != std::string::npos;
  EXPECT_TRUE(warned);
  keys["imu_noise_convention"] = "continuous  # densities";
  c = loadConfig(write(keys));
  EXPECT_EQ(c.imu_noise_convention, ImuNoiseConvention::kContinuous);
  keys["imu_noise_convention"] = "kalibr";
  EXPECT_NE(expectError(keys, "imu_noise_convention").find("kalibr"), std::string::npos);
}

TEST_F(ConfigTest, UnknownDynamicityModeIsNamed) {
  auto keys = validKeys();
  keys["dynamicity_mode"] = "\"sometimes\"";
  expectError(keys, "dynamicity_mode");
}

TEST_F(ConfigTest, UnknownKeysAreWarnedAboutNotFatal) {
  auto keys = validKeys();
  keys["max_cnnt"] = "100";
  keys["loop_closure"] = "1";  // a VINS-Fusion key we know and ignore
  const Config c = loadConfig(write(keys));
  ASSERT_EQ(c.unknown_keys.size(), 1u);
  EXPECT_EQ(c.unknown_keys[0], "max_cnnt");
}

TEST_F(ConfigTest, DynaVinsAliasesAreRead) {
  auto keys = validKeys();
  keys.erase("lambda_static");
  keys["regularization_lambda"] = "4.0";
  keys["momentum_lambda"] = "0.5";
  keys["margin_feature_thresh"] = "0.2";
  keys["dyna_on"] = "1";
  keys["event_topic"] = "\"\"";
  const Config c = loadConfig(write(keys));
  EXPECT_DOUBLE_EQ(c.lambda_static, 4.0);
  EXPECT_DOUBLE_EQ(c.lambda_momentum, 0.5);
  EXPECT_DOUBLE_EQ(c.margin_weight_thresh, 0.2);
  EXPECT_EQ(c.dynamicity_mode, DynamicityMode::kResidual);
  EXPECT_TRUE(c.unknown_keys.empty());
}

// Flags as DynaVINS, EE-VINS and VINS-Fusion configs write them: a trailing
// comment after the value, and a fraction where VINS-Fusion reads an
// integer (rounded, with a warning naming the key and the value).
TEST_F(ConfigTest, FlagsWithCommentsAndFractionsLoadAsVinsReadsThem) {
  auto keys = validKeys();
  keys["dyna_on"] = "true # do not change it";
  keys["event_topic"] = "\"\"";
  keys["estimate_td"] = "0.2142";
  keys["flow_back"] = "0.9";
  const Config c = loadConfig(write(keys));
  EXPECT_EQ(c.dynamicity_mode, DynamicityMode::kResidual);
  EXPECT_FALSE(c.estimate_td);
  EXPECT_TRUE(c.flow_back);
  int fraction_warnings = 0;
  for (const std::string& w : c.warnings) {
    if (w.find("estimate_td") != std::string::npos && w.find("0.2142") != std::string::npos) ++fraction_warnings;
    if (w.find("flow_back") != std::string::npos) ++fraction_warnings;
  }
  EXPECT_EQ(fraction_warnings, 2);
  // Still refused: a word that is no flag, and a number that rounds to neither 0 nor 1.
  keys = validKeys();
  keys["flow_back"] = "\"maybe # really\"";
  expectError(keys, "flow_back");
  keys = validKeys();
  keys["flow_back"] = "2.4";
  expectError(keys, "flow_back");
}

TEST_F(ConfigTest, MalformedYamlIsAOneLineError) {
  const std::string path = dir_ + "/broken.yaml";
  std::ofstream(path) << "%YAML:1.0\nimu: [1, 2\n  num_of_cam: {\n";
  try {
    loadConfig(path);
    FAIL() << "broken YAML loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
}

TEST_F(ConfigTest, MissingConfigFileIsNamed) {
  try {
    loadConfig(dir_ + "/absent.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.yaml"), std::string::npos);
  }
}

TEST(ShippedConfigs, AllLoad) {
  for (const std::string relative :
       {"config/viode/viode_mono_imu.yaml", "config/ecmd/ecmd_left_mono_imu.yaml", "config/euroc/euroc_mono_imu.yaml"}) {
    const Config c = loadConfig(std::string(E2VINS_SOURCE_DIR) + "/" + relative);
    EXPECT_TRUE(c.unknown_keys.empty()) << relative << ": " << (c.unknown_keys.empty() ? "" : c.unknown_keys[0]);
    EXPECT_GT(c.cameras[0].model->focalLength(), 100) << relative;
  }
}

}  // namespace
}  // namespace e2vins
