<!--
  E2-VINS: feature tracker + event front end + estimator for one config.
  The dataset launch files (ecmd, viode, sim) include this one.

    roslaunch e2vins e2vins.launch config:=/path/to/config.yaml [bag:=B.bag] [rviz:=true]
    roslaunch e2vins e2vins.launch config_file:=/path/to/config.yaml     (VINS-Fusion's spelling)

  With bag:= the bag is played here (rosbag play with its clock option),
  use_sim_time is set, and the launch ends when the bag does. Without it,
  play your bag yourself the same way, or run on live sensors.
-->
<launch>
  <arg name="config_file" default="" doc="the same as config:= (the name VINS-Fusion's launch files use)"/>
  <arg name="config" default="$(arg config_file)" doc="VINS-Fusion/E2-VINS YAML config (required: config:= or config_file:=)"/>
  <arg name="mode" default="" doc="override the config's dynamicity_mode: off | residual | events"/>
  <arg name="with_events" default="true" doc="run the event front end (dynamicity maps); false: plain frames"/>
  <arg name="bag" default="" doc="bag to play (empty: play it yourself)"/>
  <arg name="play_args" default="" doc="extra rosbag play options, e.g. '-r 0.5 -s 10'"/>
  <arg name="play_topics" default="" doc="only these bag topics (space separated; empty: all)"/>
  <arg name="play_delay" default="2" doc="s between advertising and playing, so the nodes are subscribed"/>
  <arg name="use_sim_time" default="$(eval arg('bag') != '')" doc="bag clock; true when bag:= is given"/>
  <arg name="rviz" default="false" doc="open rviz with launch/e2vins.rviz"/>
  <arg name="rviz_config" default="$(dirname)/e2vins.rviz"/>
  <arg name="gt_topic" default="" doc="ground-truth topic in the bag (Odometry/PoseStamped) for /groundtruth/path"/>
  <arg name="gt_file" default="" doc="ground-truth TUM file or ECMD gt.txt for /groundtruth/path"/>
  <arg name="gt_align" default="true" doc="overlay the ground truth on the estimator's first pose"/>
  <arg name="gt_out" default="" doc="write the ground truth received on gt_topic to this TUM file at shutdown"/>
  <arg name="output" default="screen" doc="screen | log"/>
  <arg name="vins_topics" default="false" doc="also publish under VINS-Fusion's names (/vins_estimator/odometry, imu_propagate, camera_pose, extrinsic, path, point_cloud, image_track)"/>
  <arg name="world_frame" default="world" doc="frame of odometry, path, point cloud; parent of the tf"/>
  <arg name="body_frame" default="body" doc="child frame of odometry and tf (the IMU)"/>
  <arg name="camera_frame" default="camera" doc="cam0: child of camera_pose, extrinsic and the tf body -> camera"/>

  <!-- roslaunch stops with "arg '<the name below>' is not defined" -->
  <group if="$(eval arg('config') == '')">
    <param name="e2vins_launch_error" value="$(arg config_or_config_file_is_required)"/>
  </group>
  <group if="$(eval arg('config_file') != '' and arg('config') != arg('config_file'))">
    <param name="e2vins_launch_error" value="$(arg config_and_config_file_differ_give_one)"/>
  </group>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>

  <node pkg="e2vins" type="feature_tracker_node" name="feature_tracker" output="$(arg output)" required="true">
    <param name="config_file" value="$(arg config)"/>
    <!-- both spellings: the node may subscribe with a public or a private handle -->
    <remap from="dynamicity" to="/event_frontend/dynamicity"/>
    <remap from="~dynamicity" to="/event_frontend/dynamicity"/>
  </node>

  <node if="$(arg with_events)" pkg="e2vins" type="event_frontend_node" name="event_frontend"
        output="$(arg output)" required="true">
    <param name="config_file" value="$(arg config)"/>
  </node>

  <node pkg="e2vins" type="e2vins_estimator_node" name="e2vins_estimator" output="$(arg output)" required="true">
    <param name="config_file" value="$(arg config)"/>
    <param if="$(eval arg('mode') != '')" name="mode" type="str" value="$(arg mode)"/>
    <param name="vins_topics" value="$(arg vins_topics)"/>
    <param name="world_frame" type="str" value="$(arg world_frame)"/>
    <param name="body_frame" type="str" value="$(arg body_frame)"/>
    <param name="camera_frame" type="str" value="$(arg camera_frame)"/>
    <remap from="feature" to="/feature_tracker/feature"/>
    <remap from="~feature" to="/feature_tracker/feature"/>
    <remap from="dynamicity" to="/event_frontend/dynamicity"/>
    <remap from="~dynamicity" to="/event_frontend/dynamicity"/>
  </node>

  <!-- /groundtruth/path for rviz, from a bag topic or a file -->
  <node if="$(eval arg('gt_topic') != '' or arg('gt_file') != '')" pkg="e2vins" type="groundtruth_node"
        name="groundtruth" output="$(arg output)">
    <param name="gt_topic" value="$(arg gt_topic)"/>
    <param name="gt_file" value="$(arg gt_file)"/>
    <param name="align_to_first" value="$(arg gt_align)"/>
    <param name="odometry_topic" value="/e2vins_estimator/odometry"/>
    <param name="tum_out" value="$(arg gt_out)"/>
  </node>

  <!-- required: the whole launch stops when the bag has been played -->
  <node if="$(eval arg('bag') != '')" pkg="rosbag" type="play" name="player" output="screen" required="true"
        args="$(eval ' '.join(['--clock', '-d', str(arg('play_delay')), str(arg('play_args')), str(arg('bag'))]
                              + (['--topics', str(arg('play_topics'))] if arg('play_topics') else [])))"/>

  <include if="$(arg rviz)" file="$(dirname)/rviz.launch">
    <arg name="rviz_config" value="$(arg rviz_config)"/>
  </include>
</launch>
