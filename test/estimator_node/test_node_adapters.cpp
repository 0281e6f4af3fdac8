// The ROS adapters of the nodes that need no master: the odometry message
// (REP 105: twist in the child frame), the camera pose, and which config
// file a node reads.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "node_config.h"
#include "odometry_msg.h"

namespace e2vins {
namespace {

TimedPose yawed(double yaw) {
  TimedPose pose;
  pose.t = 12.5;
  pose.p = Eigen::Vector3d(1, 2, 3);
  pose.q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return pose;
}

TEST(OdometryMsg, TwistIsInTheBodyFrame) {
  // Body yawed +90 deg: its x axis is the world's y axis. Moving along world
  // x is moving along body -y.
  const nav_msgs::Odometry msg =
      odometry_msg::toMsg(yawed(M_PI / 2), Eigen::Vector3d(2, 0, 0), ros::Time(12, 500000000), "world", "body");
  EXPECT_EQ(msg.header.frame_id, "world");
  EXPECT_EQ(msg.child_frame_id, "body");
  EXPECT_EQ(msg.header.stamp, ros::Time(12, 500000000));
  EXPECT_NEAR(msg.twist.twist.linear.x, 0.0, 1e-12);
  EXPECT_NEAR(msg.twist.twist.linear.y, -2.0, 1e-12);
  EXPECT_NEAR(msg.twist.twist.linear.z, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(msg.pose.pose.position.x, 1.0);
  EXPECT_NEAR(msg.pose.pose.orientation.w, std::cos(M_PI / 4), 1e-12);
  EXPECT_NEAR(msg.pose.pose.orientation.z, std::sin(M_PI / 4), 1e-12);
}

TEST(OdometryMsg, BodyTwistRotatedBackIsTheWorldVelocity) {
  TimedPose pose = yawed(0.0);
  pose.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()));
  const Eigen::Vector3d v_w(0.3, -1.2, 2.5);
  const nav_msgs::Odometry msg = odometry_msg::toMsg(pose, v_w, ros::Time(1, 0), "map", "imu");
  const Eigen::Vector3d v_b(msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z);
  EXPECT_LT((pose.q * v_b - v_w).norm(), 1e-12);
  EXPECT_GT((v_b - v_w).norm(), 0.1) << "the rotation must matter in this case";
  EXPECT_EQ(msg.header.frame_id, "map");
  EXPECT_EQ(msg.child_frame_id, "imu");
}

TEST(OdometryMsg, WorldAsChildKeepsTheWorldVelocity) {
  // VINS-Fusion's own odometry is labelled world -> world.
  const nav_msgs::Odometry msg =
      odometry_msg::toMsg(yawed(M_PI / 2), Eigen::Vector3d(2, 0, 0), ros::Time(1, 0), "world", "world");
  EXPECT_NEAR(msg.twist.twist.linear.x, 2.0, 1e-12);
  EXPECT_NEAR(msg.twist.twist.linear.y, 0.0, 1e-12);
}

TEST(OdometryMsg, CameraPoseIsTheBodyPoseTimesTheExtrinsic) {
  // Body yawed +90 deg at (1, 2, 3); the camera 0.1 m along the body's x axis,
  // looking along it (z forward, x right, y down).
  Eigen::Matrix4d body_T_cam = Eigen::Matrix4d::Identity();
  body_T_cam.block<3, 3>(0, 0) << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  body_T_cam.block<3, 1>(0, 3) = Eigen::Vector3d(0.1, 0, 0);
  const TimedPose camera = odometry_msg::cameraPose(yawed(M_PI / 2), body_T_cam);
  EXPECT_DOUBLE_EQ(camera.t, 12.5);
  EXPECT_LT((camera.p - Eigen::Vector3d(1, 2.1, 3)).norm(), 1e-12);
  // The camera looks along the world's y axis; its x (right) is world +x.
  EXPECT_LT((camera.q * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((camera.q * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  const TimedPose extrinsic = odometry_msg::extrinsicPose(3.0, body_T_cam);
  EXPECT_LT((extrinsic.p - Eigen::Vector3d(0.1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((extrinsic.q.toRotationMatrix() - body_T_cam.block<3, 3>(0, 0)).norm(), 1e-12);
}

const std::string kParam = "/from/param.yaml";

TEST(ChooseConfigFile, PlainArgumentAsVinsFusionTakesIt) {
  const ConfigFileChoice c = chooseConfigFile({"/x/e2vins_estimator_node", "cfg.yaml", "__name:=est", "__log:=/l"},
                                              nullptr);
  EXPECT_EQ(c.path, "cfg.yaml");
  EXPECT_EQ(c.error, "");
  EXPECT_EQ(c.warning, "");
}

TEST(ChooseConfigFile, PrivateParameterAlone) {
  const ConfigFileChoice c = chooseConfigFile({"node", "__name:=est"}, &kParam);
  EXPECT_EQ(c.path, kParam);
  EXPECT_EQ(c.error, "");
}

TEST(ChooseConfigFile, NeitherIsAnErrorNamingConfigFile) {
  const ConfigFileChoice c = chooseConfigFile({"/x/feature_tracker_node"}, nullptr);
  EXPECT_EQ(c.path, "");
  EXPECT_NE(c.error.find("config_file"), std::string::npos) << c.error;
  EXPECT_NE(c.error.find("rosrun e2vins feature_tracker_node config.yaml"), std::string::npos) << c.error;
}

TEST(ChooseConfigFile, TwoPlainArgumentsAreAnError) {
  const ConfigFileChoice c = chooseConfigFile({"node", "a.yaml", "b.yaml"}, nullptr);
  EXPECT_EQ(c.path, "");
  EXPECT_NE(c.error.find("'a.yaml'"), std::string::npos) << c.error;
  EXPECT_NE(c.error.find("'b.yaml'"), std::string::npos) << c.error;
}

TEST(ChooseConfigFile, DisagreeingOnOneCommandLineIsAnError) {
  const std::string param = "b.yaml";  // ros::init puts _config_file:= on the server too
  const ConfigFileChoice c = chooseConfigFile({"node", "a.yaml", "_config_file:=b.yaml"}, &param);
  EXPECT_EQ(c.path, "");
  EXPECT_NE(c.error.find("a.yaml"), std::string::npos) << c.error;
  EXPECT_NE(c.error.find("b.yaml"), std::string::npos) << c.error;
  EXPECT_EQ(c.error.find('\n'), std::string::npos);
}

TEST(ChooseConfigFile, AgreeingOnOneCommandLineIsFine) {
  const std::string param = "a.yaml";
  const ConfigFileChoice c = chooseConfigFile({"node", "a.yaml", "_config_file:=a.yaml"}, &param);
  EXPECT_EQ(c.path, "a.yaml");
  EXPECT_EQ(c.error, "");
  EXPECT_EQ(c.warning, "");
}

TEST(ChooseConfigFile, ArgumentWinsOverAParameterSetElsewhereWithAWarning) {
  // e.g. left on the parameter server by an earlier roslaunch
  const ConfigFileChoice c = chooseConfigFile({"node", "a.yaml"}, &kParam);
  EXPECT_EQ(c.path, "a.yaml");
  EXPECT_EQ(c.error, "");
  EXPECT_NE(c.warning.find("a.yaml"), std::string::npos) << c.warning;
  EXPECT_NE(c.warning.find(kParam), std::string::npos) << c.warning;
}

}  // namespace
}  // namespace e2vins
