// The written config loads back to the values it was written from: every key
// the loader reads, defaults included, for the shipped configs and for one
// with every optional key set away from its default.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "e2vins/common/config.h"
#include "e2vins/common/config_writer.h"

namespace e2vins {
namespace {

void expectSameValues(const Config& a, const Config& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.use_imu, b.use_imu);
  EXPECT_EQ(a.num_of_cam, b.num_of_cam);
  EXPECT_EQ(a.imu_topic, b.imu_topic);
  EXPECT_EQ(a.image0_topic, b.image0_topic);
  EXPECT_EQ(a.image1_topic, b.image1_topic);
  EXPECT_EQ(a.output_path, b.output_path);
  EXPECT_EQ(a.image_width, b.image_width);
  EXPECT_EQ(a.image_height, b.image_height);
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    EXPECT_EQ(a.cameras[i].calib_file, b.cameras[i].calib_file);
    EXPECT_EQ(a.cameras[i].body_T_cam, b.cameras[i].body_T_cam) << "camera " << i;
    EXPECT_EQ(a.cameras[i].model->focalLength(), b.cameras[i].model->focalLength());
  }
  EXPECT_EQ(a.estimate_extrinsic, b.estimate_extrinsic);
  EXPECT_EQ(a.max_cnt, b.max_cnt);
  EXPECT_EQ(a.min_dist, b.min_dist);
  EXPECT_EQ(a.freq, b.freq);
  EXPECT_EQ(a.F_threshold, b.F_threshold);
  EXPECT_EQ(a.show_track, b.show_track);
  EXPECT_EQ(a.flow_back, b.flow_back);
  EXPECT_EQ(a.init_motion_check, b.init_motion_check);
  EXPECT_EQ(a.init_from_rest, b.init_from_rest);
  EXPECT_EQ(a.max_solver_time, b.max_solver_time);
  EXPECT_EQ(a.max_num_iterations, b.max_num_iterations);
  EXPECT_EQ(a.keyframe_parallax, b.keyframe_parallax);
  EXPECT_EQ(a.window_size, b.window_size);
  EXPECT_EQ(a.stereo_min_disparity, b.stereo_min_disparity);
  if (a.use_imu) {  // without an IMU its keys are not read
    EXPECT_EQ(a.acc_n, b.acc_n);
    EXPECT_EQ(a.gyr_n, b.gyr_n);
    EXPECT_EQ(a.acc_w, b.acc_w);
    EXPECT_EQ(a.gyr_w, b.gyr_w);
    EXPECT_EQ(a.imu_noise_convention, b.imu_noise_convention);
    EXPECT_EQ(a.g_norm, b.g_norm);
  }
  EXPECT_EQ(a.estimate_td, b.estimate_td);
  EXPECT_EQ(a.td, b.td);
  EXPECT_EQ(a.rolling_shutter_readout, b.rolling_shutter_readout);
  EXPECT_EQ(a.event_topic, b.event_topic);
  EXPECT_EQ(a.event_calib_file, b.event_calib_file);
  EXPECT_EQ(a.event_window, b.event_window);
  EXPECT_EQ(a.event_momentum, b.event_momentum);
  EXPECT_EQ(a.dyn_mask_thresh, b.dyn_mask_thresh);
  EXPECT_EQ(a.dynamicity_mode, b.dynamicity_mode);
  EXPECT_EQ(a.lambda_static, b.lambda_static);
  EXPECT_EQ(a.lambda_event, b.lambda_event);
  EXPECT_EQ(a.lambda_momentum, b.lambda_momentum);
  EXPECT_EQ(a.alternating_max_iter, b.alternating_max_iter);
  EXPECT_EQ(a.alternating_converge, b.alternating_converge);
  EXPECT_EQ(a.margin_weight_thresh, b.margin_weight_thresh);
  EXPECT_EQ(a.min_effective_features, b.min_effective_features);
  const EventSynthesisConfig &s = a.event_synthesis, &t = b.event_synthesis;
  EXPECT_EQ(s.threshold_pos, t.threshold_pos);
  EXPECT_EQ(s.threshold_neg, t.threshold_neg);
  EXPECT_EQ(s.threshold_sigma, t.threshold_sigma);
  EXPECT_EQ(s.refractory_period, t.refractory_period);
  EXPECT_EQ(s.shot_noise_rate, t.shot_noise_rate);
  EXPECT_EQ(s.leak_rate, t.leak_rate);
  EXPECT_EQ(s.seed, t.seed);
}

class ConfigWriterTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir() + "/e2vins_config_writer_" +
           testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  // Writes `config`, loads it back and checks the file carries no unknown key.
  Config roundTrip(const Config& config) {
    const std::string path = dir_ + "/printed.yaml";
    std::ofstream(path) << configToYaml(config);
    const Config again = loadConfig(path);
    EXPECT_TRUE(again.unknown_keys.empty()) << again.unknown_keys.front();
    return again;
  }
  std::string dir_;
};

TEST_F(ConfigWriterTest, ShippedConfigsLoadBackToTheSameValues) {
  for (const std::string relative : {"config/viode/viode_mono_imu.yaml", "config/ecmd/ecmd_left_mono_imu.yaml",
                                     "config/euroc/euroc_mono_imu.yaml"}) {
    const Config original = loadConfig(std::string(E2VINS_SOURCE_DIR) + "/" + relative);
    expectSameValues(original, roundTrip(original), relative);
  }
}

TEST_F(ConfigWriterTest, EveryChangedValueSurvives) {
  Config c = loadConfig(std::string(E2VINS_SOURCE_DIR) + "/config/viode/viode_mono_imu.yaml");
  // Values a default would not give back, awkward ones among them (digits a
  // short print would round, a topic and a path with ": ", a negative td).
  c.imu_topic = "/imu: raw";
  c.output_path = dir_ + "/out: 1";
  c.cameras[0].body_T_cam(0, 3) = 0.1 + 1e-13;
  c.estimate_extrinsic = 2;
  c.max_cnt = 77;
  c.min_dist = 11;
  c.freq = 0;
  c.F_threshold = 0.7;
  c.show_track = !c.show_track;
  c.flow_back = !c.flow_back;
  c.init_motion_check = 2;
  c.init_from_rest = !c.init_from_rest;
  c.max_solver_time = 1.0 / 3.0;
  c.max_num_iterations = 13;
  c.keyframe_parallax = 7.25;
  c.window_size = 14;
  c.stereo_min_disparity = 2.5;
  c.acc_n = 0.0123456789012345;
  c.gyr_n = 1.1e-4;
  c.acc_w = 3e-5;
  c.gyr_w = 7e-7;
  c.g_norm = 9.80665;
  c.imu_noise_convention = ImuNoiseConvention::kContinuous;
  c.estimate_td = !c.estimate_td;
  c.td = -0.0125;
  c.rolling_shutter_readout = 0.033;
  c.event_topic = "/dvs/events";
  c.event_window = 0.02;
  c.event_momentum = 0.55;
  c.dyn_mask_thresh = 0.8;
  c.dynamicity_mode = DynamicityMode::kOff;
  c.lambda_static = 0.45;
  c.lambda_event = 2.5;
  c.lambda_momentum = 0.2;
  c.alternating_max_iter = 5;
  c.alternating_converge = 0.8;
  c.margin_weight_thresh = 0.15;
  c.min_effective_features = 25;
  c.event_synthesis.threshold_pos = 0.3;
  c.event_synthesis.threshold_neg = 0.25;
  c.event_synthesis.threshold_sigma = 0.04;
  c.event_synthesis.refractory_period = 1e-3;
  c.event_synthesis.shot_noise_rate = 0.2;
  c.event_synthesis.leak_rate = 0.07;
  c.event_synthesis.seed = 9;
  validateConfig(c);
  expectSameValues(c, roundTrip(c), "edited viode config");
}

TEST_F(ConfigWriterTest, StereoWithoutImuKeepsBothCameras) {
  Config c = loadConfig(std::string(E2VINS_SOURCE_DIR) + "/config/viode/viode_mono_imu.yaml");
  c.use_imu = false;
  c.num_of_cam = 2;
  c.image1_topic = "/cam1/image_raw";
  c.cameras.push_back(c.cameras[0]);
  c.cameras[1].body_T_cam(0, 3) = 0.11;
  validateConfig(c);
  const Config again = roundTrip(c);
  EXPECT_FALSE(again.use_imu);
  expectSameValues(c, again, "stereo, no IMU");
}

}  // namespace
}  // namespace e2vins
