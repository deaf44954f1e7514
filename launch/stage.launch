<?xml version="1.0"?>
<!-- Stage-style simulation, as the paper ran it (Stage + gmapping + move_base), without Stage:
     stage_sim (ground truth, lasers on base_scan, odom, base_pose_ground_truth, tf, /clock) and,
     per robot, mapper_node, the grid planner and navigator_node (platform_nav.launch). Each
     robot then offers what a real Scout-mini with SLAM and move_base offers: NAME/map,
     NAME/move_base, tf NAME/map -> NAME/odom -> NAME/base_link (world -> NAME/map from the
     known start poses).
       roslaunch bodyguards stage.launch mission:=tiny_corridor robots:=1 rate:=1.0 -->
<launch>
  <arg name="mission" default="tiny_corridor" doc="a mission name in worlds/, a mission YAML or a Stage .world"/>
  <arg name="robots" default="1" doc="team size, 1 to 4 (robots beyond the world's start near the mission start)"/>
  <arg name="rate" default="1.0" doc="simulated seconds per wall-clock second"/>
  <arg name="resolution" default="0.2" doc="the mappers' cell size [m] (the mission resolution)"/>
  <arg name="range_noise" default="0.0" doc="laser range noise, standard deviation [m]"/>
  <arg name="seed" default="0" doc="seed of the laser noise"/>
  <arg name="navigation" default="true" doc="run mapper, planner and navigator per robot"/>

  <param name="/use_sim_time" value="true"/>
  <node pkg="bodyguards" type="stage_sim" name="stage_sim" output="screen" required="true">
    <param name="mission" value="$(arg mission)"/>
    <param name="worlds_dir" value="$(find bodyguards)/worlds"/>
    <param name="robots" value="$(arg robots)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="range_noise" value="$(arg range_noise)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>

  <group if="$(arg navigation)">
    <include file="$(find bodyguards)/launch/platform_nav.launch" if="$(eval int(arg('robots')) >= 1)">
      <arg name="name" value="robot_0"/> <arg name="resolution" value="$(arg resolution)"/>
    </include>
    <include file="$(find bodyguards)/launch/platform_nav.launch" if="$(eval int(arg('robots')) >= 2)">
      <arg name="name" value="robot_1"/> <arg name="resolution" value="$(arg resolution)"/>
    </include>
    <include file="$(find bodyguards)/launch/platform_nav.launch" if="$(eval int(arg('robots')) >= 3)">
      <arg name="name" value="robot_2"/> <arg name="resolution" value="$(arg resolution)"/>
    </include>
    <include file="$(find bodyguards)/launch/platform_nav.launch" if="$(eval int(arg('robots')) >= 4)">
      <arg name="name" value="robot_3"/> <arg name="resolution" value="$(arg resolution)"/>
    </include>
  </group>
</launch>
