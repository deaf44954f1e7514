<?xml version="1.0"?>
<!-- One real robot (e.g. a Scout-mini running SLAM and move_base): its robot_node in its
     namespace, its place in the world frame (known initial pose), and its link to the others:
     by default its field_link (link:=field: run on the robot's own computer, on its own master,
     with the team's addresses in peers:=, docs/field_link.md), or its comm relay in hardware
     mode on one shared master (link:=relay: packets of the agents whose link quality, from the
     radio driver on ROBOT/link_quality, is above the threshold).
       roslaunch bodyguards robot.launch name:=robot_0 x:=0 y:=0 yaw:=0 map_topic:=/robot_0/map -->
<launch>
  <arg name="name" default="robot_0" doc="the robot's name and namespace: robot_INDEX"/>
  <arg name="map_topic" default="map" doc="the robot's own SLAM map (relative to its namespace, or absolute)"/>
  <arg name="move_base" default="move_base" doc="the move_base action namespace to drive"/>
  <arg name="detections" default="detected_adversaries" doc="the adversary detector's AdversaryArray topic"/>
  <arg name="map_frame" default="$(arg name)/map" doc="the frame of the SLAM map"/>
  <arg name="base_frame" default="$(arg name)/base_link" doc="the robot's base frame on tf"/>
  <arg name="x" default="0.0" doc="initial pose in the world frame [m]"/>
  <arg name="y" default="0.0" doc="initial pose in the world frame [m]"/>
  <arg name="yaw" default="0.0" doc="initial heading in the world frame [rad]"/>
  <arg name="agents" default="[operator, robot_0, robot_1]" doc="the whole team"/>
  <arg name="mission" default="$(find bodyguards)/config/mission.yaml" doc="the mission briefing (goal, speeds, ranges)"/>
  <arg name="method" default="bodyguards"/>
  <arg name="link" default="field" doc="field: this agent on its own ROS master, its field_link to the others
       (docs/field_link.md); relay: every agent on one master, this agent's comm relay in hardware mode"/>
  <arg name="peers" default="$(find bodyguards)/config/field_peers.yaml" doc="link:=field: every agent's address"/>
  <arg name="relay" default="$(eval link == 'relay')" doc="run this robot's comm relay (hardware mode)"/>
  <arg name="quality_threshold" default="-75.0" doc="eq:com's c, in the radio's units (e.g. dBm)"/>

  <rosparam command="load" file="$(arg mission)" ns="/mission"/>
  <group ns="$(arg name)">
    <node pkg="bodyguards" type="robot_node" name="robot_node" output="screen">
      <rosparam command="load" file="$(find bodyguards)/config/robot.yaml"/>
      <param name="name" value="$(arg name)"/>
      <param name="method" value="$(arg method)"/>
      <param name="map_topic" value="$(arg map_topic)"/>
      <param name="move_base" value="$(arg move_base)"/>
      <param name="detections_topic" value="$(arg detections)"/>
      <param name="map_frame" value="$(arg map_frame)"/>
      <param name="base_frame" value="$(arg base_frame)"/>
      <rosparam param="initial_pose" subst_value="true">[$(arg x), $(arg y), $(arg yaw)]</rosparam>
    </node>
    <node if="$(arg relay)" pkg="bodyguards" type="comm_relay" name="comm_relay" output="log">
      <rosparam command="load" file="$(find bodyguards)/config/comm_relay.yaml"/>
      <param name="mode" value="hardware"/>
      <param name="quality_threshold" value="$(arg quality_threshold)"/>
      <rosparam param="agents" subst_value="true">$(arg agents)</rosparam>
      <rosparam param="receivers" subst_value="true">[$(arg name)]</rosparam>
    </node>
    <node if="$(eval link == 'field')" pkg="bodyguards" type="field_link" name="field_link" output="log">
      <param name="name" value="$(arg name)"/>
      <rosparam command="load" file="$(arg peers)" param="peers"/>
      <rosparam param="world_pose" subst_value="true">[$(arg x), $(arg y), $(arg yaw)]</rosparam>
    </node>
  </group>
</launch>
