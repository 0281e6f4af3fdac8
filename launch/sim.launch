<!--
  Simulator sequences (tools/e2vins_sim writes sequence.bag, groundtruth.txt
  and config/e2vins.yaml into one folder), either layout (ecmd or viode).

    roslaunch e2vins sim.launch sequence:=/tmp/seq
    roslaunch e2vins sim.launch config:=/tmp/seq/config/e2vins.yaml   (play the bag yourself)

  sequence:= gives config, bag and ground truth; any of them can be overridden.
  The simulator's bags already hold events (both layouts): no
  frames_to_events here.
-->
<launch>
  <arg name="sequence" default="" doc="simulator output folder"/>
  <arg name="config_file" default="" doc="the same as config:= (VINS-Fusion's spelling)"/>
  <arg name="config" default="$(eval arg('config_file') or (arg('sequence') + '/config/e2vins.yaml' if arg('sequence') else ''))"/>
  <arg name="bag" default="$(eval arg('sequence') + '/sequence.bag' if arg('sequence') else '')"/>
  <arg name="gt_file" default="$(eval arg('sequence') + '/groundtruth.txt' if arg('sequence') else '')"/>
  <arg name="rviz" default="true"/>
  <arg name="use_sim_time" default="true" doc="bag clock, also when you play the bag yourself (with its clock option)"/>
  <arg name="with_events" default="true"/>
  <arg name="mode" default="" doc="override dynamicity_mode: off | residual | events"/>
  <arg name="play_args" default=""/>
  <arg name="output" default="screen"/>
  <arg name="vins_topics" default="false" doc="also publish under VINS-Fusion's topic names"/>

  <!-- neither given: stop with "arg 'config_or_sequence_is_required' is not defined" -->
  <group if="$(eval arg('config') == '')">
    <param name="sim_launch_error" value="$(arg config_or_sequence_is_required)"/>
  </group>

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
    <arg name="play_args" value="$(arg play_args)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
</launch>
