// Runs e2vins_sim as a user would, with and without --stereo, and reads the
// bag, config and meta.json back: cam1 on the layout's right topic with cam0's
// stamps, a two-camera config that loads with the layout's extrinsics, and a
// mono run that still writes one camera.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>

#include "e2vins/common/config.h"
#include "e2vins/sim/layout.h"

namespace e2vins {
namespace sim {
namespace {

namespace fs = std::filesystem;

std::string readText(const fs::path& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class SimStereoBag : public ::testing::TestWithParam<LayoutKind> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("e2vins_sim_stereo_" + std::string(toString(GetParam())) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs a short sequence into dir_/name; returns the exit status, *log the output.
  int runSim(const std::string& name, const std::string& extra, std::string* log) {
    const fs::path out = dir_ / name;
    fs::create_directories(dir_);
    const fs::path log_path = dir_ / (name + ".log");
    // ECMD keeps its events (they must stay cam0's); VIODE skips them to stay quick.
    const std::string events = GetParam() == LayoutKind::kEcmd ? "" : " --no-events";
    const std::string cmd = std::string(E2VINS_SIM_TOOL) + " --layout " + toString(GetParam()) +
                            " --level low --seed 5 --duration 0.2 --threads 1" + events + " --out " +
                            out.string() + extra + " >" + log_path.string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    *log = readText(log_path);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }

  static std::vector<sensor_msgs::Image::ConstPtr> images(rosbag::Bag& bag, const std::string& topic,
                                                          std::vector<ros::Time>* times) {
    std::vector<sensor_msgs::Image::ConstPtr> out;
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& m : view) {
      out.push_back(m.instantiate<sensor_msgs::Image>());
      times->push_back(m.getTime());
    }
    return out;
  }

  static std::set<std::string> topics(rosbag::Bag& bag) {
    std::set<std::string> out;
    rosbag::View view(bag);
    for (const rosbag::ConnectionInfo* c : view.getConnections()) out.insert(c->topic);
    return out;
  }

  fs::path dir_;
};

TEST_P(SimStereoBag, StereoRunWritesCam1WithCam0sStampsAndATwoCameraConfig) {
  const Layout layout = makeLayout(GetParam());
  std::string log;
  ASSERT_EQ(runSim("stereo", " --stereo", &log), 0) << log;
  const fs::path out = dir_ / "stereo";

  rosbag::Bag bag((out / "sequence.bag").string());
  std::vector<ros::Time> left_times, right_times;
  const auto left = images(bag, layout.image_topic, &left_times);
  const auto right = images(bag, layout.right_image_topic, &right_times);
  ASSERT_GE(left.size(), 4u);
  ASSERT_EQ(right.size(), left.size());
  for (size_t k = 0; k < left.size(); ++k) {
    ASSERT_TRUE(left[k] && right[k]);
    EXPECT_EQ(right_times[k], left_times[k]);
    EXPECT_EQ(right[k]->header.stamp, left[k]->header.stamp);
    EXPECT_EQ(right[k]->header.frame_id, layout.right_frame_id);
    EXPECT_EQ(right[k]->encoding, left[k]->encoding);
    EXPECT_EQ(right[k]->width, left[k]->width);
    EXPECT_EQ(right[k]->height, left[k]->height);
    EXPECT_NE(right[k]->data, left[k]->data);  // another viewpoint and other noise
  }
  // Events stay cam0's: no topic beyond the mono ones and the right images.
  std::set<std::string> expected = {layout.imu_topic, layout.image_topic, layout.right_image_topic};
  if (GetParam() == LayoutKind::kEcmd) expected.insert(layout.event_topic);
  if (!layout.odometry_topic.empty()) expected.insert(layout.odometry_topic);
  EXPECT_EQ(topics(bag), expected);
  bag.close();
  size_t masks = 0;
  for (const auto& entry : fs::directory_iterator(out / "masks")) masks += entry.path().extension() == ".png";
  EXPECT_EQ(masks, left.size());

  const Config c = loadConfig((out / "config" / "e2vins.yaml").string());
  EXPECT_TRUE(c.stereo());
  ASSERT_EQ(c.cameras.size(), 2u);
  EXPECT_EQ(c.image0_topic, layout.image_topic);
  EXPECT_EQ(c.image1_topic, layout.right_image_topic);
  EXPECT_EQ(fs::path(c.cameras[1].calib_file).filename(), "cam1.yaml");
  EXPECT_LT((c.cameras[0].body_T_cam - layout.body_T_cam.matrix()).norm(), 1e-9);
  EXPECT_LT((c.cameras[1].body_T_cam - layout.body_T_cam1.matrix()).norm(), 1e-9);
  const Eigen::Vector2d px(120.5, 64.25);
  EXPECT_LT((c.cameras[1].model->lift(px) - c.cameras[0].model->lift(px)).norm(), 1e-12);
  EXPECT_TRUE(c.unknown_keys.empty()) << c.unknown_keys.front();

  const std::string meta = readText(out / "meta.json");
  EXPECT_NE(meta.find("\"image1\": \"" + layout.right_image_topic + "\""), std::string::npos);
  EXPECT_NE(meta.find("\"body_T_cam1\": ["), std::string::npos);
}

TEST_P(SimStereoBag, WithoutStereoTheOutputHasOneCamera) {
  const Layout layout = makeLayout(GetParam());
  std::string log;
  ASSERT_EQ(runSim("mono", "", &log), 0) << log;
  const fs::path out = dir_ / "mono";
  rosbag::Bag bag((out / "sequence.bag").string());
  EXPECT_EQ(topics(bag).count(layout.right_image_topic), 0u);
  std::vector<ros::Time> times;
  EXPECT_GE(images(bag, layout.image_topic, &times).size(), 4u);
  bag.close();
  const Config c = loadConfig((out / "config" / "e2vins.yaml").string());
  EXPECT_EQ(c.num_of_cam, 1);
  EXPECT_FALSE(c.stereo());
  EXPECT_EQ(c.cameras.size(), 1u);
  EXPECT_TRUE(c.image1_topic.empty());
  EXPECT_FALSE(fs::exists(out / "config" / "cam1.yaml"));
  const std::string meta = readText(out / "meta.json");
  EXPECT_EQ(meta.find("image1"), std::string::npos);
  EXPECT_EQ(meta.find("body_T_cam1"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Layouts, SimStereoBag, ::testing::Values(LayoutKind::kEcmd, LayoutKind::kViode),
                         [](const ::testing::TestParamInfo<LayoutKind>& info) {
                           return std::string(toString(info.param));
                         });

TEST(SimStereoHelp, HelpDescribesStereoAndAStrayValueIsRejected) {
  const fs::path log = fs::temp_directory_path() / ("e2vins_sim_help_" + std::to_string(::getpid()) + ".log");
  ASSERT_EQ(std::system((std::string(E2VINS_SIM_TOOL) + " --help >" + log.string() + " 2>&1").c_str()), 0);
  EXPECT_NE(readText(log).find("--stereo"), std::string::npos);
  // --stereo takes no value: a value after it is an unknown argument, reported on one line.
  const int rc = std::system((std::string(E2VINS_SIM_TOOL) + " --layout ecmd --level none --seed 1 --duration 0.1 "
                              "--out /nonexistent/x --stereo yes >" + log.string() + " 2>&1")
                                 .c_str());
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 2);
  const std::string text = readText(log);
  EXPECT_NE(text.find("unknown argument 'yes'"), std::string::npos) << text;
  EXPECT_EQ(text.find('\n'), text.size() - 1) << text;
  fs::remove(log);
}

}  // namespace
}  // namespace sim
}  // namespace e2vins
