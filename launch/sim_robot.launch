<?xml version="1.0"?>
<!-- One simulated robot's nodes in its namespace: robot_node (and, optionally, the grid
     planner nodelet on the robot's merged map). Included by sim.launch once per robot. -->
<launch>
  <arg name="index" doc="robot index: the namespace is robot_INDEX"/>
  <arg name="method" default="bodyguards"/>
  <arg name="grid_planner" default="false"/>
  <group ns="robot_$(arg index)">
    <node pkg="bodyguards" type="robot_node" name="robot_node" output="log">
      <rosparam command="load" file="$(find bodyguards)/config/robot.yaml"/>
      <param name="method" value="$(arg method)"/>
    </node>
    <node if="$(arg grid_planner)" pkg="bodyguards" type="grid_planner_node" name="grid_planner" output="log">
      <remap from="map" to="merged_map"/>
    </node>
  </group>
</launch>
