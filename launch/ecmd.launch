<!--
  ECMD (left DAVIS346: frames, events as dv_ros_msgs, its 6-axis IMU).

    roslaunch e2vins ecmd.launch bag:=/data/ecmd/Dense_street_day_easy_a.bag gt_file:=/data/ecmd/gt.txt

  Only the three left-DAVIS topics are played by default (ECMD bags also
  carry LiDARs and other cameras); replace the config's typical intrinsics
  with the calibration shipped with the sequence.
-->
<launch>
  <arg name="config_file" default="" doc="the same as config:= (VINS-Fusion's spelling)"/>
  <arg name="config" default="$(eval arg('config_file') or find('e2vins') + '/config/ecmd/ecmd_left_mono_imu.yaml')"/>
  <arg name="bag" default=""/>
  <arg name="rviz" default="true"/>
  <arg name="use_sim_time" default="true" doc="bag clock, also when you play the bag yourself (with its clock option)"/>
  <arg name="with_events" default="true"/>
  <arg name="mode" default="" doc="override dynamicity_mode: off | residual | events"/>
  <arg name="gt_file" default="" doc="the sequence's gt.txt (GNSS-RTK/INS, TUM-like)"/>
  <arg name="gt_topic" default=""/>
  <arg name="play_args" default=""/>
  <arg name="play_topics" default="/DAVIS346_left/image /DAVIS346_left/events /DAVIS346_left/imu"/>
  <arg name="output" default="screen"/>
  <arg name="vins_topics" default="false" doc="also publish under VINS-Fusion's topic names"/>

  <include file="$(dirname)/e2vins.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="config_file" value="$(arg config_file)"/>
    <arg name="vins_topics" value="$(arg vins_topics)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="use_sim_time" value="$(arg use_sim_time)"/>
    <arg name="with_events" value="$(arg with_events)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="gt_file" value="$(arg gt_file)"/>
    <arg name="gt_topic" value="$(arg gt_topic)"/>
    <arg name="play_args" value="$(arg play_args)"/>
    <arg name="play_topics" value="$(arg play_topics)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
</launch>
