// Runs the add_events_to_bag executable on a small bag written here and reads
// the result back: passthrough intact, events decodable and plausible, and
// clear failures on bad arguments.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <cv_bridge/cv_bridge.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>
#include <topic_tools/shape_shifter.h>

#include "e2vins/event_frontend/event_codec.h"

namespace e2vins {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 64, kHeight = 48, kFrames = 6;
constexpr double kStart = 1600000000.0, kFrameDt = 0.05;

class AddEventsToBag : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("e2vins_add_events_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    in_ = (dir_ / "in.bag").string();
    out_ = (dir_ / "out.bag").string();
    rosbag::Bag bag(in_, rosbag::bagmode::Write);
    for (int k = 0; k < kFrames; ++k) {
      // A bright square moving right by 4 px a frame over a grey background.
      cv::Mat frame(kHeight, kWidth, CV_8UC3, cv::Scalar::all(60));
      frame(cv::Rect(8 + 4 * k, 16, 12, 12)).setTo(cv::Scalar::all(230));
      std_msgs::Header header;
      header.seq = k;
      header.stamp = ros::Time(kStart + kFrameDt * k);
      header.frame_id = "cam0";
      // Record time 3 ms after the stamp, as a recorder would.
      bag.write("/cam0/image_raw", header.stamp + ros::Duration(0.003),
                cv_bridge::CvImage(header, "bgr8", frame).toImageMsg());
      std_msgs::String note;
      note.data = "note " + std::to_string(k);
      bag.write("/note", header.stamp, note);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  int runTool(const std::string& args, std::string* output) {
    const std::string log = (dir_ / "tool.log").string();
    const int rc = std::system((std::string(E2VINS_ADD_EVENTS_TOOL) + " --quiet " + args + " >" + log + " 2>&1").c_str());
    std::ifstream f(log);
    std::stringstream ss;
    ss << f.rdbuf();
    *output = ss.str();
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }

  fs::path dir_;
  std::string in_, out_;
};

TEST_F(AddEventsToBag, CopiesEverythingAndAddsDecodableEvents) {
  std::string output;
  ASSERT_EQ(runTool("--bag " + in_ + " --out " + out_ + " --image-topic /cam0/image_raw --events-topic /cam0/events",
                    &output),
            0)
      << output;

  rosbag::Bag in(in_), out(out_);
  rosbag::View in_view(in), out_view(out, rosbag::TopicQuery(std::vector<std::string>{"/cam0/image_raw", "/note"}));
  ASSERT_EQ(in_view.size(), out_view.size());
  auto a = in_view.begin();
  for (auto b = out_view.begin(); b != out_view.end(); ++a, ++b) {
    EXPECT_EQ(a->getTopic(), b->getTopic());
    EXPECT_EQ(a->getTime(), b->getTime());
    EXPECT_EQ(a->getMD5Sum(), b->getMD5Sum());
    EXPECT_EQ(a->size(), b->size());
  }

  rosbag::View events_view(out, rosbag::TopicQuery("/cam0/events"));
  // 5 intervals of 50 ms in packets of 10 ms.
  ASSERT_EQ(events_view.size(), 25u);
  size_t total = 0, on = 0, outside = 0;
  double last_t = 0.0;
  for (const rosbag::MessageInstance& m : events_view) {
    EXPECT_EQ(m.getDataType(), "dvs_msgs/EventArray");
    EXPECT_EQ(m.getMD5Sum(), kEventArrayMd5);
    auto shifter = m.instantiate<topic_tools::ShapeShifter>();
    ASSERT_TRUE(shifter);
    std::vector<uint8_t> bytes(shifter->size());
    ros::serialization::OStream stream(bytes.data(), bytes.size());
    shifter->write(stream);
    EventPacket packet;
    std::string error;
    ASSERT_TRUE(decodeEventPacket(bytes.data(), bytes.size(), &packet, &error)) << error;
    EXPECT_EQ(packet.width, static_cast<uint32_t>(kWidth));
    EXPECT_EQ(packet.height, static_cast<uint32_t>(kHeight));
    EXPECT_EQ(packet.frame_id, "cam0");
    for (const Event& e : packet.events) {
      EXPECT_GE(e.t, last_t);
      last_t = e.t;
      EXPECT_GT(e.t, kStart);
      EXPECT_LE(e.t, kStart + kFrameDt * (kFrames - 1) + 1e-6);
      outside += (e.y < 16 || e.y >= 28) ? 1 : 0;  // rows the square never touches
      on += e.polarity ? 1 : 0;
    }
    if (!packet.events.empty()) {
      EXPECT_NEAR(packet.stamp, packet.events.back().t, 1e-6);
    }
    // Packets are recorded near their frame, at the same 3 ms offset.
    EXPECT_NEAR(m.getTime().toSec() - packet.stamp, 0.003, 1e-3);
    total += packet.events.size();
  }
  // Each step uncovers 4x12 px (OFF) and covers 4x12 px (ON), ~6 events each.
  EXPECT_GT(total, 5u * 2 * 48 * 4);
  EXPECT_NEAR(static_cast<double>(on) / total, 0.5, 0.1);
  // Elsewhere only shot and leak noise: ~0.15 Hz x 2300 px x 0.25 s.
  EXPECT_LT(outside, total / 20);
}

TEST_F(AddEventsToBag, BadArgumentsFailWithOneClearLine) {
  std::string output;
  EXPECT_NE(runTool("--bag " + in_ + " --out " + out_ + " --image-topic /nope --events-topic /e", &output), 0);
  EXPECT_NE(output.find("has no topic /nope"), std::string::npos) << output;
  EXPECT_NE(runTool("--bag " + in_ + " --out " + out_ + " --image-topic /note --events-topic /e", &output), 0);
  EXPECT_NE(output.find("not sensor_msgs/Image"), std::string::npos) << output;
  EXPECT_NE(runTool("--bag " + in_ + " --out " + out_ + " --image-topic /cam0/image_raw --events-topic /note", &output),
            0);
  EXPECT_NE(output.find("already has a topic /note"), std::string::npos) << output;
  EXPECT_NE(runTool("--bag " + (dir_ / "missing.bag").string() + " --out " + out_ +
                        " --image-topic /cam0/image_raw --events-topic /e",
                    &output),
            0);
  EXPECT_NE(output.find("cannot read bag"), std::string::npos) << output;
  EXPECT_NE(runTool("--bag " + in_ + " --out " + out_ + " --image-topic /cam0/image_raw", &output), 0);
  EXPECT_NE(output.find("--events-topic is required"), std::string::npos) << output;
  EXPECT_NE(runTool("--bag " + in_ + " --out " + out_ + " --image-topic /cam0/image_raw --events-topic /e --type x",
                    &output),
            0);
  EXPECT_NE(output.find("--type 'x'"), std::string::npos) << output;
  EXPECT_NE(runTool("--bag " + in_ + " --out " + out_ + " --image-topic /cam0/image_raw --events-topic /e --flow-step 0",
                    &output),
            0);
  EXPECT_NE(output.find("--flow-step '0'"), std::string::npos) << output;
}

}  // namespace
}  // namespace e2vins
