<?xml version="1.0"?>
<package format="3">
  <name>e2vins</name>
  <version>0.1.0</version>
  <description>E2-VINS: event-enhanced visual-inertial SLAM for dynamic scenes (VINS-Fusion compatible).</description>
  <maintainer email="team@e2vins.invalid">E2-VINS team</maintainer>
  <license>GPLv3</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <depend>tf2_ros</depend>
  <depend>topic_tools</depend>
  <depend>eigen</depend>
  <depend>libceres-dev</depend>
  <depend>libopencv-dev</depend>
  <depend>suitesparse</depend>

  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-rosbag</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
</package>
