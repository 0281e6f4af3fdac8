<!--
  VIODE (cam0 + IMU; ground truth /odometry in the bag). VIODE has no
  events: frames_to_events makes them from cam0 in line, on the config's
  event_topic (/cam0/events), for the event front end.

    roslaunch e2vins viode.launch bag:=/data/viode/city_day/3_high.bag

  events_from_frames:=false when the bag already holds events on that topic
  (e.g. a simulator bag of the viode layout).
-->
<launch>
  <arg name="config_file" default="" doc="the same as config:= (VINS-Fusion's spelling)"/>
  <arg name="config" default="$(eval arg('config_file') or find('e2vins') + '/config/viode/viode_mono_imu.yaml')"/>
  <arg name="bag" default=""/>
  <arg name="rviz" default="true"/>
  <arg name="use_sim_time" default="true" doc="bag clock, also when you play the bag yourself (with its clock option)"/>
  <arg name="with_events" default="true"/>
  <arg name="mode" default="" doc="override dynamicity_mode: off | residual | events"/>
  <arg name="events_from_frames" default="$(arg with_events)"/>
  <arg name="gt_topic" default="/odometry" doc="VIODE's ground truth (nav_msgs/Odometry)"/>
  <arg name="gt_file" default=""/>
  <arg name="play_args" default=""/>
  <arg name="play_topics" default=""/>
  <arg name="output" default="screen"/>
  <arg name="vins_topics" default="false" doc="also publish under VINS-Fusion's topic names"/>

  <node if="$(arg events_from_frames)" pkg="e2vins" type="frames_to_events_node" name="frames_to_events"
        output="$(arg output)" required="true">
    <param name="config_file" value="$(arg config)"/>
  </node>

  <include file="$(dirname)/e2vins.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="config_file" value="$(arg config_file)"/>
    <arg name="vins_topics" value="$(arg vins_topics)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="use_sim_time" value="$(arg use_sim_time)"/>
    <arg name="with_events" value="$(arg with_events)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="gt_topic" value="$(eval '' if arg('gt_file') else arg('gt_topic'))"/>
    <arg name="gt_file" value="$(arg gt_file)"/>
    <arg name="play_args" value="$(arg play_args)"/>
    <arg name="play_topics" value="$(arg play_topics)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
</launch>
