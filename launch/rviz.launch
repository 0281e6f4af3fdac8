<!--
  rviz with the E2-VINS display set: estimator path against /groundtruth/path,
  odometry, point cloud, track image, event-count, dynamicity and
  feature-weight images; fixed frame world.

    roslaunch e2vins rviz.launch [rviz_config:=my.rviz]

  config:= and bag:= are accepted so every launch file takes the same
  arguments; a bag given here is played too (with clock), as in e2vins.launch.
-->
<launch>
  <arg name="config" default="" doc="unused here; accepted for a uniform command line"/>
  <arg name="config_file" default="" doc="unused here, as config"/>
  <arg name="bag" default="" doc="optional bag to play with clock"/>
  <arg name="rviz" default="true" doc="false: start nothing (uniform command line)"/>
  <arg name="rviz_config" default="$(dirname)/e2vins.rviz"/>

  <param if="$(eval arg('bag') != '')" name="use_sim_time" value="true"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
  <node if="$(eval arg('bag') != '')" pkg="rosbag" type="play" name="player" output="screen" required="true"
        args="--clock -d 2 $(arg bag)"/>
</launch>
