<?xml version="1.0"?>
<!-- The operator's tablet on hardware: operator_node (its map only from delivered packets,
     the safe path for the human to follow), its place in the world frame, its link to the
     robots (link:=field, the default: its field_link on the tablet's own master; link:=relay:
     its comm relay in hardware mode on a shared master), and optionally RViz as the operator's
     screen. The tablet's localisation publishes operator/pose (geometry_msgs/PoseStamped).
       roslaunch bodyguards operator.launch x:=0 y:=0 rviz:=true -->
<launch>
  <arg name="x" default="0.0" doc="initial pose in the world frame [m]"/>
  <arg name="y" default="0.0" doc="initial pose in the world frame [m]"/>
  <arg name="yaw" default="0.0" doc="initial heading in the world frame [rad]"/>
  <arg name="agents" default="[operator, robot_0, robot_1]" doc="the whole team"/>
  <arg name="mission" default="$(find bodyguards)/config/mission.yaml" doc="the mission briefing (goal, speeds, ranges)"/>
  <arg name="method" default="bodyguards"/>
  <arg name="link" default="field" doc="field: this agent on its own ROS master, its field_link to the others
       (docs/field_link.md); relay: every agent on one master, this agent's comm relay in hardware mode"/>
  <arg name="peers" default="$(find bodyguards)/config/field_peers.yaml" doc="link:=field: every agent's address"/>
  <arg name="relay" default="$(eval link == 'relay')" doc="run the operator's comm relay (hardware mode)"/>
  <arg name="quality_threshold" default="-75.0" doc="eq:com's c, in the radio's units (e.g. dBm)"/>
  <arg name="rviz" default="false" doc="show RViz, the view fitted to the start and the briefing's goal (rviz_launcher; needs rviz installed)"/>

  <rosparam command="load" file="$(arg mission)" ns="/mission"/>
  <group ns="operator">
    <node pkg="bodyguards" type="operator_node" name="operator_node" output="screen">
      <rosparam command="load" file="$(find bodyguards)/config/operator.yaml"/>
      <param name="method" value="$(arg method)"/>
      <rosparam param="initial_pose" subst_value="true">[$(arg x), $(arg y), $(arg yaw)]</rosparam>
    </node>
    <node if="$(arg relay)" pkg="bodyguards" type="comm_relay" name="comm_relay" output="log">
      <rosparam command="load" file="$(find bodyguards)/config/comm_relay.yaml"/>
      <param name="mode" value="hardware"/>
      <param name="quality_threshold" value="$(arg quality_threshold)"/>
      <rosparam param="agents" subst_value="true">$(arg agents)</rosparam>
      <rosparam param="receivers">[operator]</rosparam>
    </node>
    <node if="$(eval link == 'field')" pkg="bodyguards" type="field_link" name="field_link" output="log">
      <param name="name" value="operator"/>
      <rosparam command="load" file="$(arg peers)" param="peers"/>
      <rosparam param="world_pose" subst_value="true">[$(arg x), $(arg y), $(arg yaw)]</rosparam>
    </node>
  </group>
  <node if="$(arg rviz)" pkg="bodyguards" type="rviz_launcher" name="rviz"
        args="--briefing $(arg mission) --fit $(arg x),$(arg y)"/>
</launch>
