<!-- Test only: rosbag play (clock, required) via launch/rviz.launch plus the
     groundtruth node on the bag's /odometry, under sim time. -->
<launch>
  <arg name="bag"/>
  <arg name="tum_out"/>
  <include file="$(find e2vins)/launch/rviz.launch">
    <arg name="bag" value="$(arg bag)"/>
    <arg name="rviz" value="false"/>
  </include>
  <node pkg="e2vins" type="groundtruth_node" name="groundtruth" output="screen">
    <param name="gt_topic" value="/odometry"/>
    <param name="tum_out" value="$(arg tum_out)"/>
    <param name="min_interval" value="0.0"/>
  </node>
</launch>
